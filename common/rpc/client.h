#pragma once
// A ZeroMQ DEALER client: many requests in flight at once over one connection per endpoint, a
// deadline per request, late replies dropped, retries with backoff only on UNAVAILABLE for
// idempotent methods, and calls spread over several replicas of one service (least in-flight first).
#include <google/protobuf/message.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/status/status.h"

namespace cellplan::rpc {

struct ClientOptions {
  // Replicas of one service. Each entry may be a comma-separated list, and a tcp host name that
  // resolves to several addresses counts as one replica per address (docker compose --scale).
  std::vector<std::string> endpoints;
  int max_attempts = 4;  // for idempotent calls that get UNAVAILABLE
  std::chrono::milliseconds initial_backoff{20};
  // A replica that does not answer (no reply and no connection) is UNAVAILABLE after this long;
  // the call is then retried elsewhere if idempotent.
  std::chrono::milliseconds unavailable_after{2000};
  size_t max_payload_bytes = 64u << 20;
  // Host names are looked up again this often (0 = never), so replicas added or removed by
  // docker compose --scale are picked up.
  std::chrono::milliseconds re_resolve_interval{5000};
  // CurveZMQ: this client's secret key file and the server's public key file (both, or neither).
  // A server that does not list this client's key refuses the handshake: calls then end
  // UNAUTHENTICATED.
  std::string curve_secret_key_file;
  std::string curve_server_key_file;
};

struct CallOptions {
  std::chrono::milliseconds deadline{0};  // 0 = none
  bool idempotent = false;
  // Raised (by any thread) to give the call up: it returns CANCELLED within about 10 ms and the
  // server is told to stop its work (RequestEnvelope.cancel). Null = not cancellable. A call whose
  // deadline passes locally tells the server the same.
  const std::atomic<bool>* cancel = nullptr;
};

class Client {
 public:
  explicit Client(ClientOptions options);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Blocking unary call; thread-safe (many threads may call at once). On a non-OK status the
  // response is left untouched and the status carries the server's message and field.
  Status Call(const std::string& method, const google::protobuf::Message& request,
              google::protobuf::Message* response, const CallOptions& options = {});

  // Blocking streaming call: on_item is called on the calling thread with each item's payload,
  // in arrival order; returns the stream's final status.
  Status CallStreamRaw(const std::string& method, const google::protobuf::Message& request,
                       const std::function<void(const std::string& payload)>& on_item,
                       const CallOptions& options = {});

  template <class Item>
  Status CallStream(const std::string& method, const google::protobuf::Message& request,
                    const std::function<void(const Item&)>& on_item,
                    const CallOptions& options = {}) {
    Status parse_error;
    Status s = CallStreamRaw(method, request, [&](const std::string& payload) {
      Item item;
      if (!item.ParseFromString(payload)) {
        parse_error = {StatusCode::kDataLoss, "stream item does not parse as " + item.GetTypeName(),
                       ""};
        return;
      }
      on_item(item);
    }, options);
    return parse_error.ok() ? s : parse_error;
  }

  size_t replica_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellplan::rpc
