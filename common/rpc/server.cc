#include "common/rpc/server.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <algorithm>
#include <stdexcept>
#include <thread>
#include <vector>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "cellplan/v1/health.pb.h"
#include "common/rpc/curve.h"
#include "common/rpc/envelope.h"
#include "common/rpc/signal_block.h"

namespace cellplan::rpc {

using Clock = std::chrono::steady_clock;

double CallContext::RemainingMs() const {
  const auto d = deadline();
  if (d == Clock::time_point::max()) return 1e12;
  return std::chrono::duration<double, std::milli>(d - Clock::now()).count();
}

namespace {

struct Method {
  bool streaming = false;
  bool on_io_thread = false;  // cheap built-ins (Health) answered without queueing behind work
  UnaryHandler unary;
  StreamHandler stream;
};

struct Task {
  std::string identity;
  uint64_t id = 0;
  std::shared_ptr<std::atomic<bool>> cancelled = std::make_shared<std::atomic<bool>>(false);
  std::string method;
  std::string payload;
  Clock::time_point received;
  Clock::time_point deadline = Clock::time_point::max();
  uint32_t deadline_ms = 0;
  const Method* handler = nullptr;
  limits::Reservation memory;  // the request-size estimate, held until the reply is sent
};

struct Outgoing {
  std::string identity;
  std::string bytes;
};

}  // namespace

// State shared by the I/O thread and the workers. Held by shared_ptr so a handler that overruns
// the drain bound at shutdown can finish on a detached thread without touching freed memory.
struct Core {
  ServerOptions options;
  std::map<std::string, Method> methods;
  Clock::time_point started = Clock::now();
  int wake_fd = -1;

  std::mutex out_mu;
  std::deque<Outgoing> out;

  std::mutex task_mu;
  std::condition_variable task_cv;
  std::condition_variable idle_cv;
  std::deque<Task> tasks;
  int running = 0;
  bool stop_workers = false;

  // Calls queued or running, by (peer identity, request id), so that a cancel or a vanished peer
  // reaches them.
  std::mutex live_mu;
  std::map<std::pair<std::string, uint64_t>, std::weak_ptr<std::atomic<bool>>> live;

  std::atomic<bool> draining{false};
  std::atomic<bool> io_stop{false};
  std::atomic<uint32_t> in_flight{0};

  Core() { wake_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC); }
  ~Core() {
    if (wake_fd >= 0) close(wake_fd);
  }
  void Wake() {
    uint64_t one = 1;
    (void)!write(wake_fd, &one, sizeof one);
  }
  // Thread-safe: hands a reply to the I/O thread, the only one that touches the ROUTER.
  void Send(const std::string& identity, const cellplan::v1::ReplyEnvelope& reply) {
    {
      std::lock_guard lk(out_mu);
      out.push_back({identity, reply.SerializeAsString()});
    }
    Wake();
  }
  void Track(const Task& t) {
    std::lock_guard lk(live_mu);
    live[{t.identity, t.id}] = t.cancelled;
  }
  void Untrack(const Task& t) {
    std::lock_guard lk(live_mu);
    live.erase({t.identity, t.id});
  }
  // Raises the cancel flag of one call (id given) or of every call of a peer.
  int Cancel(const std::string& identity, std::optional<uint64_t> id) {
    std::lock_guard lk(live_mu);
    int n = 0;
    for (auto it = live.lower_bound({identity, id.value_or(0)});
         it != live.end() && it->first.first == identity && (!id || it->first.second == *id); ++it) {
      if (auto flag = it->second.lock()) {
        flag->store(true);
        ++n;
      }
    }
    return n;
  }
  int workers() const {
    int n = options.workers > 0 ? options.workers : static_cast<int>(std::thread::hardware_concurrency());
    return n > 0 ? n : 1;
  }
};

namespace {

void LogRequest(const Task& t, const Status& s) {
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t.received).count();
  if (s.ok()) {
    spdlog::debug("rpc id={} method={} code=OK ms={:.2f}", t.id, t.method, ms);
  } else {
    spdlog::warn("rpc id={} method={} code={} ms={:.2f} field='{}' message='{}'", t.id, t.method,
                 StatusCodeName(s.code), ms, s.field, s.message);
  }
}

void Finish(Core& core, const Task& t, const Status& s, std::string payload, bool streaming) {
  cellplan::v1::ReplyEnvelope reply;
  reply.set_request_id(t.id);
  reply.set_kind(streaming ? cellplan::v1::STREAM_END : cellplan::v1::UNARY);
  SetReplyStatus(s, &reply);
  if (s.ok()) reply.set_payload(std::move(payload));
  core.Send(t.identity, reply);
  LogRequest(t, s);
}

class ContextImpl final : public CallContext {
 public:
  ContextImpl(Core& core, const Task& task, bool streaming)
      : core_(core), task_(task), streaming_(streaming) {}
  uint64_t request_id() const override { return task_.id; }
  const std::string& method() const override { return task_.method; }
  Clock::time_point deadline() const override { return task_.deadline; }
  limits::MemoryBudget& memory() const override { return *core_.options.memory_budget; }
  size_t max_payload_bytes() const override { return core_.options.max_payload_bytes; }
  const std::atomic<bool>& cancelled() const override { return *task_.cancelled; }
  void Write(const google::protobuf::Message& item) override {
    if (!streaming_) {
      throw StatusError({StatusCode::kInternal,
                         "Write() called by the unary method " + task_.method, ""});
    }
    cellplan::v1::ReplyEnvelope reply;
    reply.set_request_id(task_.id);
    reply.set_kind(cellplan::v1::STREAM_ITEM);
    item.SerializeToString(reply.mutable_payload());
    if (reply.payload().size() > core_.options.max_payload_bytes) {
      throw StatusError({StatusCode::kResourceExhausted,
                         "stream item of " + std::to_string(reply.payload().size()) +
                             " bytes exceeds the limit of " +
                             std::to_string(core_.options.max_payload_bytes) + " bytes",
                         "payload"});
    }
    {
      std::lock_guard lk(mu_);
      reply.set_sequence(sequence_++);
      // Sent under the lock so items from several threads keep their sequence order.
      core_.Send(task_.identity, reply);
    }
  }

 private:
  Core& core_;
  const Task& task_;
  bool streaming_;
  std::mutex mu_;
  uint32_t sequence_ = 0;
};

// Runs a handler, mapping exceptions to statuses, and sends the final reply.
void Execute(Core& core, const Task& t) {
  const Method& m = *t.handler;
  Status s;
  std::string out;
  ContextImpl ctx(core, t, m.streaming);
  try {
    s = m.streaming ? m.stream(ctx, t.payload) : m.unary(ctx, t.payload, &out);
  } catch (const StatusError& e) {
    s = e.status();
  } catch (const std::exception& e) {
    s = {StatusCode::kInternal, std::string("handler threw: ") + e.what(), ""};
  } catch (...) {
    s = {StatusCode::kInternal, "handler threw a non-standard exception", ""};
  }
  if (s.ok() && out.size() > core.options.max_payload_bytes) {
    s = {StatusCode::kResourceExhausted,
         "response of " + std::to_string(out.size()) + " bytes exceeds the limit of " +
             std::to_string(core.options.max_payload_bytes) + " bytes",
         "payload"};
  }
  Finish(core, t, s, std::move(out), m.streaming);
}

void WorkerLoop(std::shared_ptr<Core> core) {
  for (;;) {
    Task t;
    {
      std::unique_lock lk(core->task_mu);
      core->task_cv.wait(lk, [&] { return core->stop_workers || !core->tasks.empty(); });
      if (core->tasks.empty()) return;
      t = std::move(core->tasks.front());
      core->tasks.pop_front();
      ++core->running;
    }
    if (t.cancelled->load()) {
      Finish(*core, t, {StatusCode::kCancelled, "cancelled by the caller before a worker picked it up", ""},
             "", t.handler->streaming);
    } else if (Clock::now() >= t.deadline) {
      const double queued =
          std::chrono::duration<double, std::milli>(Clock::now() - t.received).count();
      Finish(*core, t,
             {StatusCode::kDeadlineExceeded,
              "deadline of " + std::to_string(t.deadline_ms) + " ms passed after " +
                  std::to_string(static_cast<int>(queued)) +
                  " ms in the queue, before a worker picked the request up",
              ""},
             "", t.handler->streaming);
    } else {
      Execute(*core, t);
    }
    core->Untrack(t);
    core->in_flight.fetch_sub(1);
    {
      std::lock_guard lk(core->task_mu);
      --core->running;
    }
    core->idle_cv.notify_all();
  }
}

void HandleIncoming(Core& core, std::vector<std::string>& frames) {
  Task t;
  t.received = Clock::now();
  t.identity = std::move(frames.front());
  std::vector<std::string> rest(std::make_move_iterator(frames.begin() + 1),
                                std::make_move_iterator(frames.end()));
  cellplan::v1::RequestEnvelope env;
  Status s = DecodeRequestFrames(rest, core.options.max_payload_bytes, &env);
  t.id = env.request_id();
  t.method = env.method().empty() ? "<none>" : env.method();
  if (!s.ok()) {
    Finish(core, t, s, "", false);
    return;
  }
  if (env.cancel()) {
    const int n = core.Cancel(t.identity, t.id);
    spdlog::debug("rpc id={} method={}: cancel from the caller ({} call)", t.id, t.method, n);
    return;  // no reply
  }
  auto it = core.methods.find(env.method());
  if (it == core.methods.end()) {
    Finish(core, t,
           {StatusCode::kUnimplemented,
            "method '" + env.method() + "' is not served by " + core.options.service_name, "method"},
           "", false);
    return;
  }
  t.handler = &it->second;
  t.payload = std::move(*env.mutable_payload());
  t.deadline_ms = env.deadline_ms();
  if (env.deadline_ms() > 0) t.deadline = t.received + std::chrono::milliseconds(env.deadline_ms());
  if (t.handler->on_io_thread) {
    Execute(core, t);
    return;
  }
  if (core.draining.load()) {
    Finish(core, t, {StatusCode::kUnavailable, core.options.service_name + " is shutting down", ""},
           "", t.handler->streaming);
    return;
  }
  {
    const uint64_t estimate = limits::SatMul(t.payload.size(), kRequestMemoryFactor);
    Status admitted = core.options.memory_budget->TryReserve(
        estimate, "a request of " + std::to_string(t.payload.size()) + " bytes", &t.memory);
    if (!admitted.ok()) {
      admitted.field = "payload";
      Finish(core, t, admitted, "", t.handler->streaming);
      return;
    }
  }
  core.in_flight.fetch_add(1);
  core.Track(t);
  {
    std::lock_guard lk(core.task_mu);
    core.tasks.push_back(std::move(t));
  }
  core.task_cv.notify_one();
}

void IoLoop(std::shared_ptr<Core> core, zmq::socket_t router) {
  zmq::pollitem_t items[] = {{router.handle(), 0, ZMQ_POLLIN, 0},
                             {nullptr, core->wake_fd, ZMQ_POLLIN, 0}};
  std::deque<Outgoing> out;
  // After the stop request the loop runs on briefly: a client's DEALER (ZMQ_IMMEDIATE) discards
  // replies still unread when it sees the connection close, so the last replies must arrive well
  // before the close does. Requests arriving meanwhile get UNAVAILABLE (draining).
  constexpr auto kCloseGrace = std::chrono::milliseconds(100);
  std::optional<Clock::time_point> close_at;
  for (;;) {
    if (!close_at && core->io_stop.load()) close_at = Clock::now() + kCloseGrace;
    const bool stopping = close_at && Clock::now() >= *close_at;
    {
      std::lock_guard lk(core->out_mu);
      out.swap(core->out);
    }
    for (auto& o : out) {
      try {
        std::array<zmq::const_buffer, 3> parts = {zmq::buffer(o.identity), zmq::const_buffer(),
                                                  zmq::buffer(o.bytes)};
        // ROUTER_MANDATORY: a reply to a peer that is gone fails with EHOSTUNREACH instead of
        // vanishing; over the high-water mark it fails with EAGAIN. Either way it is dropped.
        zmq::send_multipart(router, parts, zmq::send_flags::dontwait);
      } catch (const zmq::error_t& e) {
        if (e.num() == EHOSTUNREACH) {
          // The caller is gone: whatever it still has running here is work for nobody.
          const int n = core->Cancel(o.identity, std::nullopt);
          if (n > 0) spdlog::info("rpc: a caller vanished; {} of its call(s) cancelled", n);
        } else {
          spdlog::warn("rpc: reply of {} bytes not sent: {}", o.bytes.size(), e.what());
        }
      }
    }
    out.clear();
    if (stopping) break;
    try {
      auto timeout = std::chrono::milliseconds(200);
      if (close_at) {
        timeout = std::clamp(std::chrono::ceil<std::chrono::milliseconds>(*close_at - Clock::now()),
                             std::chrono::milliseconds(1), timeout);
      }
      zmq::poll(items, 2, timeout);
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      spdlog::error("rpc: poll failed, I/O thread stops: {}", e.what());
      break;
    }
    if (items[1].revents & ZMQ_POLLIN) {
      uint64_t v;
      (void)!read(core->wake_fd, &v, sizeof v);
    }
    if (items[0].revents & ZMQ_POLLIN) {
      // Bounded batch so replies keep flowing under a flood of requests.
      for (int i = 0; i < 256; ++i) {
        std::vector<std::string> frames;
        try {
          std::vector<zmq::message_t> msgs;
          if (!zmq::recv_multipart(router, std::back_inserter(msgs), zmq::recv_flags::dontwait)) break;
          for (auto& m : msgs) frames.push_back(m.to_string());
        } catch (const zmq::error_t& e) {
          if (e.num() == EINTR) continue;
          spdlog::warn("rpc: receive failed: {}", e.what());
          break;
        }
        if (frames.empty()) {
          spdlog::warn("rpc: message without an identity frame dropped");
          continue;
        }
        HandleIncoming(*core, frames);
      }
    }
  }
  router.close();
}

}  // namespace

struct Server::Impl {
  std::shared_ptr<Core> core = std::make_shared<Core>();
  std::unique_ptr<zmq::context_t> ctx;
  std::unique_ptr<ZapAllowList> zap;  // before ctx is reset: its socket belongs to ctx
  std::thread io;
  std::vector<std::thread> workers;
  std::string bound;
  bool started = false;
  bool stopped = false;
};

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->core->options = std::move(options);
  if (!impl_->core->options.memory_budget)
    impl_->core->options.memory_budget = std::make_shared<limits::MemoryBudget>();
  Core* core = impl_->core.get();
  const std::string health = core->options.service_name + "/Health";
  AddUnary<cellplan::v1::HealthRequest, cellplan::v1::HealthResponse>(
      health, [core](CallContext&, const cellplan::v1::HealthRequest&,
                     cellplan::v1::HealthResponse* r) {
        r->set_status(core->draining.load() ? cellplan::v1::HealthResponse::NOT_SERVING
                                            : cellplan::v1::HealthResponse::SERVING);
        r->set_service(core->options.service_name);
        r->set_version(core->options.version);
        r->set_uptime_s(std::chrono::duration<double>(Clock::now() - core->started).count());
        r->set_in_flight(core->in_flight.load());
        r->set_workers(static_cast<uint32_t>(core->workers()));
        return Status::Ok();
      });
  core->methods[health].on_io_thread = true;
}

Server::~Server() { Shutdown(); }

void Server::AddRawUnary(const std::string& method, UnaryHandler handler) {
  if (impl_->started) throw std::logic_error("rpc: AddRawUnary(" + method + ") after Start()");
  if (impl_->core->methods.count(method)) spdlog::warn("rpc: method {} registered twice; the last wins", method);
  Method m;
  m.unary = std::move(handler);
  impl_->core->methods[method] = std::move(m);
}

void Server::AddRawStreaming(const std::string& method, StreamHandler handler) {
  if (impl_->started) throw std::logic_error("rpc: AddRawStreaming(" + method + ") after Start()");
  if (impl_->core->methods.count(method)) spdlog::warn("rpc: method {} registered twice; the last wins", method);
  Method m;
  m.streaming = true;
  m.stream = std::move(handler);
  impl_->core->methods[method] = std::move(m);
}

void Server::Start() {
  if (impl_->started) return;
  Core& core = *impl_->core;
  // Our threads (and libzmq's, created with the first socket) leave SIGINT/SIGTERM to main.
  SignalBlock block;
  impl_->ctx = std::make_unique<zmq::context_t>(1);
  zmq::socket_t router(*impl_->ctx, zmq::socket_type::router);
  if (!core.options.curve_secret_key_file.empty()) {
    // CurveZMQ: encrypted, and only the listed client keys get past the handshake (ZAP).
    if (core.options.curve_allow_file.empty()) {
      throw std::runtime_error("rpc: " + core.options.service_name +
                               ": a CURVE secret key needs an allow file of client public keys");
    }
    const CurveKeyPair keys = LoadSecretKeyFile(core.options.curve_secret_key_file);
    impl_->zap = std::make_unique<ZapAllowList>(*impl_->ctx, LoadAllowFile(core.options.curve_allow_file));
    router.set(zmq::sockopt::curve_server, true);
    router.set(zmq::sockopt::curve_secretkey, keys.secret_key);
    router.set(zmq::sockopt::zap_domain, "cellplan");
    spdlog::info("rpc: {} requires CURVE (server key {})", core.options.service_name, keys.public_key);
  }
  router.set(zmq::sockopt::maxmsgsize, MaxMessageSize(core.options.max_payload_bytes));
  router.set(zmq::sockopt::linger, 1000);
  router.set(zmq::sockopt::sndhwm, 100000);
  router.set(zmq::sockopt::rcvhwm, 100000);
  router.set(zmq::sockopt::router_mandatory, true);
  std::string endpoint = core.options.endpoint;
  if (endpoint.size() > 2 && endpoint.compare(endpoint.size() - 2, 2, ":0") == 0) {
    endpoint.replace(endpoint.size() - 1, 1, "*");  // libzmq spells "ephemeral port" as '*'
  }
  try {
    router.bind(endpoint);
  } catch (const zmq::error_t& e) {
    router.close();
    impl_->ctx.reset();
    throw std::runtime_error("rpc: cannot bind " + core.options.service_name + " to '" +
                             core.options.endpoint + "': " + e.what());
  }
  impl_->bound = router.get(zmq::sockopt::last_endpoint);
  core.started = Clock::now();
  impl_->started = true;
  for (int i = 0; i < core.workers(); ++i) impl_->workers.emplace_back(WorkerLoop, impl_->core);
  impl_->io = std::thread(IoLoop, impl_->core, std::move(router));
}

void Server::Shutdown() {
  if (!impl_->started || impl_->stopped) return;
  impl_->stopped = true;
  Core& core = *impl_->core;
  core.draining = true;
  int overran = 0;
  {
    std::unique_lock lk(core.task_mu);
    core.idle_cv.wait_until(lk, Clock::now() + core.options.drain_timeout,
                            [&] { return core.tasks.empty() && core.running == 0; });
    for (const Task& t : core.tasks) {
      Finish(core, t, {StatusCode::kUnavailable, core.options.service_name + " is shutting down", ""},
             "", t.handler->streaming);
      core.Untrack(t);
      core.in_flight.fetch_sub(1);
    }
    core.tasks.clear();
    overran = core.running;
    core.stop_workers = true;
  }
  core.task_cv.notify_all();
  core.io_stop = true;
  core.Wake();
  impl_->io.join();
  if (overran > 0) {
    spdlog::warn("rpc: {} handler(s) still running after the {} ms drain bound; abandoning them",
                 overran, core.options.drain_timeout.count());
    for (auto& w : impl_->workers) w.detach();
  } else {
    for (auto& w : impl_->workers) w.join();
  }
  impl_->workers.clear();
  impl_->zap.reset();
  impl_->ctx.reset();
}

namespace {
int g_signal_pipe[2] = {-1, -1};
extern "C" void OnStopSignal(int) {
  char c = 1;
  (void)!write(g_signal_pipe[1], &c, 1);
}
}  // namespace

int Server::RunUntilSignalled() {
  if (g_signal_pipe[0] < 0 && pipe2(g_signal_pipe, O_CLOEXEC | O_NONBLOCK) != 0) {
    throw std::runtime_error("rpc: cannot create the signal pipe");
  }
  for (char c; read(g_signal_pipe[0], &c, 1) == 1;) {
  }  // a signal left over from an earlier run must not stop this one
  struct sigaction sa {}, old_int{}, old_term{};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  try {
    Start();
  } catch (...) {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    throw;
  }
  const Core& core = *impl_->core;
  spdlog::info("{} {} serving on {} ({} workers, max payload {} MiB)", core.options.service_name,
               core.options.version, impl_->bound, core.workers(),
               core.options.max_payload_bytes >> 20);
  for (;;) {
    pollfd p{g_signal_pipe[0], POLLIN, 0};
    int rc = poll(&p, 1, -1);
    if (rc > 0) {
      char c;
      if (read(g_signal_pipe[0], &c, 1) == 1) break;
    }
  }
  spdlog::info("{}: stop signal received; draining {} in-flight request(s)", core.options.service_name,
               core.in_flight.load());
  Shutdown();
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  spdlog::info("{}: stopped", core.options.service_name);
  return 0;
}

std::string Server::bound_endpoint() const { return impl_->bound; }

uint32_t Server::in_flight() const { return impl_->core->in_flight.load(); }

const std::shared_ptr<limits::MemoryBudget>& Server::memory_budget() const {
  return impl_->core->options.memory_budget;
}

}  // namespace cellplan::rpc
