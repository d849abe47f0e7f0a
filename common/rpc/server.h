#pragma once
// A ZeroMQ ROUTER server speaking cellplan.v1 envelopes, gRPC style: each request is dispatched to
// a pool of worker threads; replies carry the request id; streaming methods send several items then
// an end marker.
#include <google/protobuf/message.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "common/limits/memory_budget.h"
#include "common/status/status.h"

namespace cellplan::rpc {

struct ServerOptions {
  std::string service_name;  // "cellplan.v1.IkService": Health is served as "<service_name>/Health"
  std::string endpoint;      // "tcp://127.0.0.1:5601"; port 0 binds an ephemeral port
  int workers = 0;           // 0 = std::thread::hardware_concurrency()
  size_t max_payload_bytes = 64u << 20;
  std::chrono::milliseconds drain_timeout{5000};  // bound on finishing in-flight work at shutdown
  std::string version = "0.1.0";
  // The process's memory budget (null = an unlimited one). Every request queued or running holds
  // kRequestMemoryFactor x its payload size against it (the payload, its parsed form and working
  // copies); one that does not fit is answered RESOURCE_EXHAUSTED without running the handler.
  // Handlers reserve their own larger estimates through CallContext::memory().
  std::shared_ptr<limits::MemoryBudget> memory_budget;
  // CurveZMQ (common/rpc/curve.h): both set = encrypted, and only clients whose public key is in
  // the allow file get a connection; both empty = plain (the loopback default).
  std::string curve_secret_key_file;
  std::string curve_allow_file;
};

inline constexpr uint64_t kRequestMemoryFactor = 4;

// What a handler knows about the call it serves.
class CallContext {
 public:
  virtual ~CallContext() = default;
  virtual uint64_t request_id() const = 0;
  virtual const std::string& method() const = 0;
  // time_point::max() when the caller set no deadline.
  virtual std::chrono::steady_clock::time_point deadline() const = 0;
  bool DeadlineExpired() const { return std::chrono::steady_clock::now() >= deadline(); }
  // Milliseconds left; a large number when there is no deadline.
  double RemainingMs() const;
  // The process's memory budget, for estimates of what the handler is about to allocate.
  virtual limits::MemoryBudget& memory() const = 0;
  // The largest reply payload the server sends (ServerOptions::max_payload_bytes).
  virtual size_t max_payload_bytes() const = 0;
  // Raised when the caller gave up: it sent a cancel for this call (its deadline passed or it
  // cancelled explicitly), or it is gone (a reply or stream item could not be routed to it).
  // Long handlers check it and stop; the flag lives as long as the call. Thread-safe.
  virtual const std::atomic<bool>& cancelled() const = 0;
  bool Cancelled() const { return cancelled().load(std::memory_order_relaxed); }
  // Streaming methods only: sends one item now. Thread-safe.
  virtual void Write(const google::protobuf::Message& item) = 0;
};

// Raw handlers work on serialised payloads; the typed helpers below wrap them.
using UnaryHandler =
    std::function<Status(CallContext&, const std::string& request, std::string* response)>;
using StreamHandler = std::function<Status(CallContext&, const std::string& request)>;

class Server {
 public:
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // `method` is the full name, "cellplan.v1.IkService/SolveWorkpieces". Register before Start().
  // Marked idempotent methods are documented for clients; the server treats all alike.
  void AddRawUnary(const std::string& method, UnaryHandler handler);
  void AddRawStreaming(const std::string& method, StreamHandler handler);

  // Parses Req (INVALID_ARGUMENT "payload" on failure), calls fn, serialises Resp. A StatusError
  // thrown by fn becomes the reply's status; any other exception becomes INTERNAL.
  template <class Req, class Resp>
  void AddUnary(const std::string& method,
                std::function<Status(CallContext&, const Req&, Resp*)> fn) {
    AddRawUnary(method, [fn](CallContext& ctx, const std::string& in, std::string* out) {
      Req req;
      if (!req.ParseFromString(in)) {
        return Status{StatusCode::kInvalidArgument, "request payload does not parse as " +
                                                        req.GetTypeName(), "payload"};
      }
      Resp resp;
      Status s = fn(ctx, req, &resp);
      if (s.ok()) resp.SerializeToString(out);
      return s;
    });
  }
  // Items are sent with ctx.Write(item); the returned status ends the stream.
  template <class Req>
  void AddStreaming(const std::string& method, std::function<Status(CallContext&, const Req&)> fn) {
    AddRawStreaming(method, [fn](CallContext& ctx, const std::string& in) {
      Req req;
      if (!req.ParseFromString(in)) {
        return Status{StatusCode::kInvalidArgument, "request payload does not parse as " +
                                                        req.GetTypeName(), "payload"};
      }
      return fn(ctx, req);
    });
  }

  // Binds and starts the I/O and worker threads. Throws std::runtime_error if the bind fails.
  void Start();
  // Stops accepting new requests, finishes in-flight ones (bounded by drain_timeout), stops threads.
  void Shutdown();
  // Start(), then block until SIGINT/SIGTERM, then Shutdown(). Returns the process exit code (0).
  int RunUntilSignalled();
  // The endpoint actually bound (resolves port 0).
  std::string bound_endpoint() const;
  uint32_t in_flight() const;
  // The budget requests are admitted against (shared with long-lived state such as caches).
  const std::shared_ptr<limits::MemoryBudget>& memory_budget() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellplan::rpc
