#include "common/rpc/client.h"

#include <spdlog/spdlog.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <optional>
#include <stdexcept>
#include <condition_variable>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "common/rpc/endpoints.h"
#include "common/rpc/curve.h"
#include "common/rpc/envelope.h"
#include "common/rpc/signal_block.h"

namespace cellplan::rpc {

using Clock = std::chrono::steady_clock;

namespace {

std::chrono::milliseconds Ms(Clock::duration d) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(d);
}

// One blocked Call/CallStreamRaw. Guarded by Impl::mu.
struct CallState {
  uint64_t id = 0;
  size_t replica = 0;
  bool streaming = false;
  std::string method;
  std::condition_variable cv;
  std::deque<std::string> items;
  bool done = false;
  Status status;
  std::string payload;
};

struct Outbound {
  size_t replica;
  uint64_t id;
  bool control = false;  // a cancel: sent if connected, never tracked, no reply expected
  std::string bytes;
  std::string service;  // for the Health probe
  Clock::time_point queued;
};

// One endpoint. Sockets and the bookkeeping below `// I/O thread only` are touched only by the
// I/O thread; the rest is guarded by Impl::mu.
struct Replica {
  std::string endpoint;
  int in_flight = 0;
  bool connected = false;
  bool ever_connected = false;  // a replica still connecting is not held against
  bool retired = false;  // gone from DNS; not chosen any more
  Clock::time_point down_until{};  // failed a probe; chosen only when nothing better exists

  // I/O thread only.
  std::unique_ptr<zmq::socket_t> dealer;
  std::unique_ptr<zmq::socket_t> monitor;
  std::deque<Outbound> unsent;                   // waiting for a connection
  std::map<uint64_t, Clock::time_point> sent;    // id -> sent at, no final reply yet
  std::string service;                           // of the latest call, for probes
  Clock::time_point last_heard{};
  uint64_t probe_id = 0;
  Clock::time_point probe_sent{};
};

}  // namespace

struct CurveClientKeys {
  CurveKeyPair keys;
  std::string server_key;
};

struct Client::Impl {
  ClientOptions opt;
  std::optional<CurveClientKeys> curve;  // set from opt before the first replica is added
  zmq::context_t ctx{1};
  int wake_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  std::atomic<uint64_t> next_id{1};
  std::atomic<bool> stop{false};
  std::thread io;

  std::mutex mu;
  std::vector<std::unique_ptr<Replica>> replicas;  // only grows (stable indices)
  std::unordered_map<uint64_t, std::shared_ptr<CallState>> pending;
  std::deque<Outbound> outbox;
  size_t rotate = 0;
  bool any_named = false;

  ~Impl() {
    if (wake_fd >= 0) close(wake_fd);
  }
  void Wake() {
    uint64_t one = 1;
    (void)!write(wake_fd, &one, sizeof one);
  }

  // mu held. Adds a replica and its sockets (called before the I/O thread runs or on it).
  void AddReplica(const std::string& endpoint);
  // mu held. Completes a call with a final status; false if it already completed or timed out.
  bool CompleteLocked(uint64_t id, Status status, std::string payload);
  void FailReplica(Replica& r, const Status& status);

  Status Invoke(const std::string& method, const google::protobuf::Message& request, bool streaming,
                const std::function<void(const std::string&)>* on_item, const CallOptions& options,
                std::string* response);
  Status Attempt(const std::string& method, const std::string& payload, bool streaming,
                 const std::function<void(const std::string&)>* on_item, Clock::time_point deadline,
                 const std::atomic<bool>* cancel, std::vector<size_t>* tried, bool* got_items,
                 std::string* response);
  // mu held. Forgets a call given up locally and tells its server to stop working on it.
  void AbandonLocked(const CallState& call);

  void IoLoop();
  void FlushUnsent(Replica& r, Clock::time_point now);
  void OnMonitorEvent(Replica& r);
  void OnReply(Replica& r, Clock::time_point now);
  void Housekeeping(Clock::time_point now);
  void ReResolve();
};

void Client::Impl::AddReplica(const std::string& endpoint) {
  auto r = std::make_unique<Replica>();
  r->endpoint = endpoint;
  const size_t index = replicas.size();
  r->dealer = std::make_unique<zmq::socket_t>(ctx, zmq::socket_type::dealer);
  r->dealer->set(zmq::sockopt::linger, 0);
  // Queue nothing for a peer that is not connected: we keep unsent requests ourselves, so a dead
  // replica cannot swallow them.
  r->dealer->set(zmq::sockopt::immediate, true);
  r->dealer->set(zmq::sockopt::ipv6, true);
  r->dealer->set(zmq::sockopt::maxmsgsize, MaxMessageSize(opt.max_payload_bytes));
  r->dealer->set(zmq::sockopt::reconnect_ivl, 100);
  r->dealer->set(zmq::sockopt::reconnect_ivl_max, 1000);
  r->dealer->set(zmq::sockopt::sndhwm, 100000);
  if (curve) {
    r->dealer->set(zmq::sockopt::curve_serverkey, curve->server_key);
    r->dealer->set(zmq::sockopt::curve_publickey, curve->keys.public_key);
    r->dealer->set(zmq::sockopt::curve_secretkey, curve->keys.secret_key);
  }
  const std::string mon = "inproc://cellplan-rpc-monitor-" +
                          std::to_string(reinterpret_cast<uintptr_t>(this)) + "-" +
                          std::to_string(index);
  zmq_socket_monitor(r->dealer->handle(), mon.c_str(),
                     ZMQ_EVENT_HANDSHAKE_SUCCEEDED | ZMQ_EVENT_DISCONNECTED |
                         ZMQ_EVENT_HANDSHAKE_FAILED_AUTH | ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL);
  r->monitor = std::make_unique<zmq::socket_t>(ctx, zmq::socket_type::pair);
  r->monitor->connect(mon);
  try {
    r->dealer->connect(endpoint);
  } catch (const zmq::error_t& e) {
    spdlog::warn("rpc client: cannot connect to '{}': {}", endpoint, e.what());
    r->retired = true;
  }
  replicas.push_back(std::move(r));
}

bool Client::Impl::CompleteLocked(uint64_t id, Status status, std::string payload) {
  auto it = pending.find(id);
  if (it == pending.end()) return false;
  auto call = it->second;
  pending.erase(it);
  replicas[call->replica]->in_flight--;
  call->done = true;
  call->status = std::move(status);
  call->payload = std::move(payload);
  call->cv.notify_all();
  return true;
}

void Client::Impl::FailReplica(Replica& r, const Status& status) {
  std::lock_guard lk(mu);
  int failed = 0;
  for (auto& [id, at] : r.sent) failed += CompleteLocked(id, status, "");
  for (auto& o : r.unsent) failed += CompleteLocked(o.id, status, "");
  r.sent.clear();
  r.unsent.clear();
  r.probe_id = 0;
  if (failed > 0) {
    spdlog::warn("rpc client: {} call(s) to {} failed: {}", failed, r.endpoint, status.message);
  }
}

void Client::Impl::AbandonLocked(const CallState& call) {
  if (pending.erase(call.id) == 0) return;
  replicas[call.replica]->in_flight--;
  cellplan::v1::RequestEnvelope env;
  env.set_request_id(call.id);
  env.set_method(call.method);
  env.set_cancel(true);
  Outbound o{call.replica, call.id, true, env.SerializeAsString(), "", Clock::now()};
  outbox.push_back(std::move(o));
  Wake();
}

Status Client::Impl::Attempt(const std::string& method, const std::string& payload, bool streaming,
                             const std::function<void(const std::string&)>* on_item,
                             Clock::time_point deadline, const std::atomic<bool>* cancel,
                             std::vector<size_t>* tried, bool* got_items, std::string* response) {
  if (cancel && cancel->load()) return {StatusCode::kCancelled, method + " cancelled by the caller", ""};
  auto call = std::make_shared<CallState>();
  call->streaming = streaming;
  call->method = method;
  std::unique_lock lk(mu);
  // Least in-flight first, among connected healthy replicas not yet tried by this call; ties
  // rotate so idle replicas share the load.
  const auto now = Clock::now();
  size_t best = replicas.size();
  std::tuple<int, int, int, size_t> best_key{};
  const size_t n = replicas.size();
  for (size_t k = 0; k < n; ++k) {
    const size_t i = (rotate + k) % n;
    const Replica& r = *replicas[i];
    if (r.retired) continue;
    const bool was_tried = std::find(tried->begin(), tried->end(), i) != tried->end();
    const bool healthy = (r.connected || !r.ever_connected) && now >= r.down_until;
    std::tuple<int, int, int, size_t> key{was_tried ? 1 : 0, healthy ? 0 : 1, r.in_flight, k};
    if (best == n || key < best_key) {
      best = i;
      best_key = key;
    }
  }
  if (best == n) return {StatusCode::kUnavailable, "no endpoints configured for " + method, ""};
  rotate = (best + 1) % n;
  tried->push_back(best);
  Replica& r = *replicas[best];
  call->id = next_id.fetch_add(1);
  call->replica = best;
  r.in_flight++;
  pending[call->id] = call;
  cellplan::v1::RequestEnvelope env;
  env.set_request_id(call->id);
  env.set_method(method);
  if (deadline != Clock::time_point::max()) {
    auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - now).count();
    env.set_deadline_ms(static_cast<uint32_t>(
        std::clamp<int64_t>(left, 1, std::numeric_limits<uint32_t>::max())));
  }
  env.set_payload(payload);
  outbox.push_back({best, call->id, false, env.SerializeAsString(), ServiceOfMethod(method), now});
  const std::string endpoint = r.endpoint;
  Wake();
  for (;;) {
    if (!call->items.empty()) {
      std::string item = std::move(call->items.front());
      call->items.pop_front();
      *got_items = true;
      lk.unlock();
      try {
        (*on_item)(item);
      } catch (...) {
        // The caller's callback gave up on the stream: forget the call, then let it propagate.
        lk.lock();
        AbandonLocked(*call);
        throw;
      }
      lk.lock();
      continue;
    }
    if (call->done) {
      if (response != nullptr) *response = std::move(call->payload);
      return call->status;
    }
    if (cancel && cancel->load()) {
      AbandonLocked(*call);
      return {StatusCode::kCancelled, method + " cancelled by the caller", ""};
    }
    // A cancellable call wakes every 10 ms to look at its flag.
    const Clock::time_point wake =
        cancel ? std::min(deadline, Clock::now() + std::chrono::milliseconds(10)) : deadline;
    if (wake == Clock::time_point::max()) {
      call->cv.wait(lk);  // no deadline: only a reply or a replica failure ends the wait
      continue;
    }
    if (call->cv.wait_until(lk, wake) == std::cv_status::timeout && !call->done &&
        call->items.empty() && Clock::now() >= deadline) {
      // A reply arriving later finds no pending call and is dropped; the server stops its work.
      AbandonLocked(*call);
      return {StatusCode::kDeadlineExceeded,
              "deadline exceeded waiting for " + method + " from " + endpoint, ""};
    }
  }
}

Status Client::Impl::Invoke(const std::string& method, const google::protobuf::Message& request,
                            bool streaming, const std::function<void(const std::string&)>* on_item,
                            const CallOptions& options, std::string* response) {
  std::string payload;
  if (!request.SerializeToString(&payload)) {
    return {StatusCode::kInvalidArgument, "request does not serialise (missing required fields?)",
            "request"};
  }
  if (payload.size() > opt.max_payload_bytes) {
    return {StatusCode::kResourceExhausted,
            "request payload of " + std::to_string(payload.size()) + " bytes exceeds the limit of " +
                std::to_string(opt.max_payload_bytes) + " bytes",
            "payload"};
  }
  const auto deadline = options.deadline.count() > 0 ? Clock::now() + options.deadline
                                                     : Clock::time_point::max();
  const int attempts = options.idempotent ? std::max(1, opt.max_attempts) : 1;
  std::vector<size_t> tried;
  auto backoff = opt.initial_backoff;
  for (int attempt = 1;; ++attempt) {
    bool got_items = false;
    Status s = Attempt(method, payload, streaming, on_item, deadline, options.cancel, &tried,
                       &got_items, response);
    // Retry only what cannot have had an effect the caller saw: UNAVAILABLE, idempotent, and for
    // streams only before the first item.
    if (s.code != StatusCode::kUnavailable || attempt >= attempts || got_items) return s;
    if (Clock::now() + backoff >= deadline) return s;
    spdlog::debug("rpc client: {} attempt {} UNAVAILABLE ({}); retrying in {} ms", method, attempt,
                  s.message, backoff.count());
    std::this_thread::sleep_for(backoff);
    backoff = std::min(backoff * 2, std::chrono::milliseconds(1000));
    {
      // Once every replica was tried, start over (one may have come back).
      std::lock_guard lk(mu);
      if (tried.size() >= replicas.size()) tried.clear();
    }
  }
}

void Client::Impl::FlushUnsent(Replica& r, Clock::time_point now) {
  while (!r.unsent.empty()) {
    Outbound& o = r.unsent.front();
    if (o.control) {
      // A cancel, best effort: a server that never got the request ignores it; one that is gone
      // needs none.
      r.sent.erase(o.id);
      std::array<zmq::const_buffer, 2> parts = {zmq::const_buffer(), zmq::buffer(o.bytes)};
      try {
        (void)zmq::send_multipart(*r.dealer, parts, zmq::send_flags::dontwait);
      } catch (const zmq::error_t&) {
      }
      r.unsent.pop_front();
      continue;
    }
    {
      std::lock_guard lk(mu);
      if (!pending.count(o.id)) {  // timed out while waiting for a connection
        r.unsent.pop_front();
        continue;
      }
    }
    try {
      std::array<zmq::const_buffer, 2> parts = {zmq::const_buffer(), zmq::buffer(o.bytes)};
      if (!zmq::send_multipart(*r.dealer, parts, zmq::send_flags::dontwait)) return;  // no peer yet
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) return;
      Status s{StatusCode::kUnavailable, "send to " + r.endpoint + " failed: " + e.what(), ""};
      std::lock_guard lk(mu);
      CompleteLocked(o.id, s, "");
      r.unsent.pop_front();
      continue;
    }
    if (r.sent.empty()) r.last_heard = std::max(r.last_heard, now);  // silence counts from here
    r.sent[o.id] = now;
    r.service = o.service;
    r.unsent.pop_front();
  }
}

void Client::Impl::OnMonitorEvent(Replica& r) {
  for (;;) {
    std::vector<zmq::message_t> msgs;
    try {
      if (!zmq::recv_multipart(*r.monitor, std::back_inserter(msgs), zmq::recv_flags::dontwait)) return;
    } catch (const zmq::error_t&) {
      return;
    }
    if (msgs.empty() || msgs[0].size() < 2) continue;
    uint16_t event;
    memcpy(&event, msgs[0].data(), sizeof event);
    if (event == ZMQ_EVENT_HANDSHAKE_SUCCEEDED) {
      std::lock_guard lk(mu);
      r.connected = true;
      r.ever_connected = true;
      r.down_until = {};
      r.last_heard = Clock::now();
      spdlog::debug("rpc client: connected to {}", r.endpoint);
    } else if (event == ZMQ_EVENT_DISCONNECTED) {
      // Replies that arrived before the connection closed are already queued: take them first,
      // so a server that answered and then exited is not reported as lost.
      OnReply(r, Clock::now());
      {
        std::lock_guard lk(mu);
        r.connected = false;
      }
      spdlog::debug("rpc client: disconnected from {}", r.endpoint);
      FailReplica(r, {StatusCode::kUnavailable, "connection to " + r.endpoint + " lost", ""});
    } else if (event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH || event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) {
      // The server's ZAP handler refused our CURVE key (or the security mechanisms differ):
      // retrying cannot help, so the calls waiting for this replica end now.
      spdlog::warn("rpc client: {} refused the handshake ({})", r.endpoint,
                   event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH ? "client key not allowed" : "security mismatch");
      FailReplica(r, {StatusCode::kUnauthenticated,
                      r.endpoint + " refused this client's CURVE handshake (" +
                          (event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH ? std::string("key not allowed")
                                                                     : std::string("security mismatch")) +
                          ")",
                      ""});
    }
  }
}

void Client::Impl::OnReply(Replica& r, Clock::time_point now) {
  for (int batch = 0; batch < 256; ++batch) {
    std::vector<std::string> frames;
    try {
      std::vector<zmq::message_t> msgs;
      if (!zmq::recv_multipart(*r.dealer, std::back_inserter(msgs), zmq::recv_flags::dontwait)) return;
      for (auto& m : msgs) frames.push_back(m.to_string());
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      return;
    }
    r.last_heard = now;
    cellplan::v1::ReplyEnvelope reply;
    std::string error;
    if (!DecodeReplyFrames(frames, &reply, &error)) {
      spdlog::warn("rpc client: malformed reply from {} dropped: {}", r.endpoint, error);
      continue;
    }
    const uint64_t id = reply.request_id();
    if (id == r.probe_id && id != 0) {
      r.probe_id = 0;
      continue;
    }
    std::lock_guard lk(mu);
    auto it = pending.find(id);
    if (it == pending.end()) {
      spdlog::debug("rpc client: late reply id={} from {} dropped", id, r.endpoint);
      r.sent.erase(id);
      continue;
    }
    const bool streaming = it->second->streaming;
    if (reply.kind() == cellplan::v1::STREAM_ITEM && !streaming) {
      r.sent.erase(id);
      CompleteLocked(id,
                     {StatusCode::kFailedPrecondition,
                      it->second->method + " is a streaming method; use CallStream", "method"},
                     "");
      continue;  // its remaining replies are dropped as late
    }
    if (reply.kind() == cellplan::v1::UNARY && streaming && reply.code() == cellplan::v1::OK) {
      r.sent.erase(id);
      CompleteLocked(id,
                     {StatusCode::kFailedPrecondition,
                      it->second->method + " is a unary method; use Call", "method"},
                     "");
      continue;
    }
    if (reply.kind() == cellplan::v1::STREAM_ITEM) {
      it->second->items.push_back(std::move(*reply.mutable_payload()));
      it->second->cv.notify_all();
      continue;
    }
    r.sent.erase(id);
    CompleteLocked(id, StatusFromReply(reply), std::move(*reply.mutable_payload()));
  }
}

void Client::Impl::Housekeeping(Clock::time_point now) {
  const auto half = std::max(opt.unavailable_after / 2, std::chrono::milliseconds(1));
  for (auto& rp : replicas) {
    Replica& r = *rp;
    // Requests that found no connection within unavailable_after.
    while (!r.unsent.empty() && now - r.unsent.front().queued >= opt.unavailable_after) {
      if (r.unsent.front().control) {
        r.unsent.pop_front();
        continue;
      }
      std::lock_guard lk(mu);
      r.down_until = now + opt.unavailable_after;
      CompleteLocked(r.unsent.front().id,
                     {StatusCode::kUnavailable,
                      "no connection to " + r.endpoint + " within " +
                          std::to_string(opt.unavailable_after.count()) + " ms",
                      ""},
                     "");
      r.unsent.pop_front();
    }
    // Forget calls that timed out locally.
    {
      std::lock_guard lk(mu);
      for (auto it = r.sent.begin(); it != r.sent.end();) {
        it = pending.count(it->first) ? std::next(it) : r.sent.erase(it);
      }
    }
    if (r.sent.empty()) {
      r.probe_id = 0;
      continue;
    }
    // Heartbeat: a replica with work that has been silent for half of unavailable_after gets a
    // Health probe (answered by the server's I/O thread, even when all workers are busy); no answer
    // within the other half means it is dead or hung.
    if (r.probe_id != 0) {
      if (now - r.probe_sent >= half) {
        {
          std::lock_guard lk(mu);
          r.down_until = now + opt.unavailable_after;
        }
        FailReplica(r, {StatusCode::kUnavailable,
                        r.endpoint + " did not answer for " +
                            std::to_string(Ms(now - r.last_heard).count()) + " ms (health probe unanswered)",
                        ""});
      }
      continue;
    }
    if (now - r.last_heard >= half) {
      cellplan::v1::RequestEnvelope env;
      env.set_request_id(next_id.fetch_add(1));
      env.set_method(r.service + "/Health");
      env.set_deadline_ms(static_cast<uint32_t>(half.count()));
      const std::string bytes = env.SerializeAsString();
      std::array<zmq::const_buffer, 2> parts = {zmq::const_buffer(), zmq::buffer(bytes)};
      try {
        if (zmq::send_multipart(*r.dealer, parts, zmq::send_flags::dontwait)) {
          r.probe_id = env.request_id();
          r.probe_sent = now;
        }
      } catch (const zmq::error_t&) {
      }
      if (r.probe_id == 0) {
        FailReplica(r, {StatusCode::kUnavailable, r.endpoint + " is not connected", ""});
      }
    }
  }
}

void Client::Impl::ReResolve() {
  const std::vector<std::string> now = ResolveEndpoints(opt.endpoints);
  std::lock_guard lk(mu);
  for (auto& r : replicas) {
    const bool present = std::find(now.begin(), now.end(), r->endpoint) != now.end();
    if (r->retired == present) {
      spdlog::info("rpc client: replica {} {}", r->endpoint, present ? "is back" : "is gone from DNS");
      r->retired = !present;
    }
  }
  for (const auto& e : now) {
    bool known = false;
    for (auto& r : replicas) known = known || r->endpoint == e;
    if (!known) {
      spdlog::info("rpc client: new replica {}", e);
      AddReplica(e);
    }
  }
}

void Client::Impl::IoLoop() {
  auto last_resolve = Clock::now();
  auto last_housekeeping = Clock::now();
  std::vector<zmq::pollitem_t> items;
  while (!stop.load()) {
    const auto now = Clock::now();
    std::deque<Outbound> batch;
    {
      std::lock_guard lk(mu);
      batch.swap(outbox);
    }
    for (auto& o : batch) {
      Replica& r = *replicas[o.replica];
      r.unsent.push_back(std::move(o));
    }
    for (auto& r : replicas) FlushUnsent(*r, now);
    // Timers need ~10 ms resolution; scanning in-flight calls on every message would be wasteful.
    if (now - last_housekeeping >= std::chrono::milliseconds(10)) {
      last_housekeeping = now;
      Housekeeping(now);
    }
    if (any_named && opt.re_resolve_interval.count() > 0 &&
        now - last_resolve >= opt.re_resolve_interval) {
      last_resolve = now;
      ReResolve();
    }

    items.clear();
    items.push_back({nullptr, wake_fd, ZMQ_POLLIN, 0});
    for (auto& r : replicas) {
      items.push_back({r->dealer->handle(), 0, ZMQ_POLLIN, 0});
      items.push_back({r->monitor->handle(), 0, ZMQ_POLLIN, 0});
    }
    try {
      zmq::poll(items.data(), items.size(), std::chrono::milliseconds(20));
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      spdlog::error("rpc client: poll failed: {}", e.what());
      break;
    }
    if (items[0].revents & ZMQ_POLLIN) {
      uint64_t v;
      (void)!read(wake_fd, &v, sizeof v);
    }
    const auto after = Clock::now();
    for (size_t i = 0; i < replicas.size() && 1 + 2 * i + 1 < items.size(); ++i) {
      if (items[1 + 2 * i].revents & ZMQ_POLLIN) OnReply(*replicas[i], after);
      if (items[1 + 2 * i + 1].revents & ZMQ_POLLIN) OnMonitorEvent(*replicas[i]);
    }
  }
  std::lock_guard lk(mu);
  for (auto& [id, call] : pending) {
    call->done = true;
    call->status = {StatusCode::kCancelled, "client destroyed while the call was in flight", ""};
    call->cv.notify_all();
  }
  pending.clear();
  for (auto& r : replicas) {
    zmq_socket_monitor(r->dealer->handle(), nullptr, 0);
    r->monitor->close();
    r->dealer->close();
  }
}

Client::Client(ClientOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->opt = std::move(options);
  if (!impl_->opt.curve_secret_key_file.empty() || !impl_->opt.curve_server_key_file.empty()) {
    if (impl_->opt.curve_secret_key_file.empty() || impl_->opt.curve_server_key_file.empty()) {
      throw std::runtime_error("rpc client: CURVE needs both a secret key file and the server's public key file");
    }
    impl_->curve = CurveClientKeys{LoadSecretKeyFile(impl_->opt.curve_secret_key_file),
                                   LoadPublicKeyFile(impl_->opt.curve_server_key_file)};
  }
  SignalBlock block;  // libzmq's threads and ours leave SIGINT/SIGTERM to the main thread
  for (const auto& e : SplitEndpoints(impl_->opt.endpoints)) impl_->any_named |= NeedsResolution(e);
  {
    std::lock_guard lk(impl_->mu);
    for (const auto& e : ResolveEndpoints(impl_->opt.endpoints)) impl_->AddReplica(e);
  }
  if (impl_->replicas.empty()) spdlog::warn("rpc client: no endpoints configured");
  impl_->io = std::thread([this] { impl_->IoLoop(); });
}

Client::~Client() {
  impl_->stop = true;
  impl_->Wake();
  impl_->io.join();
}

Status Client::Call(const std::string& method, const google::protobuf::Message& request,
                    google::protobuf::Message* response, const CallOptions& options) {
  std::string payload;
  Status s = impl_->Invoke(method, request, false, nullptr, options, &payload);
  if (!s.ok()) return s;
  if (response != nullptr && !response->ParseFromString(payload)) {
    return {StatusCode::kDataLoss,
            "response payload of " + method + " does not parse as " + response->GetTypeName(), ""};
  }
  return s;
}

Status Client::CallStreamRaw(const std::string& method, const google::protobuf::Message& request,
                             const std::function<void(const std::string& payload)>& on_item,
                             const CallOptions& options) {
  return impl_->Invoke(method, request, true, &on_item, options, nullptr);
}

size_t Client::replica_count() const {
  std::lock_guard lk(impl_->mu);
  size_t n = 0;
  for (auto& r : impl_->replicas) n += !r->retired;
  return n;
}

}  // namespace cellplan::rpc
