// Contract test: cellplan-echo-server (built on common/rpc) started as a real process.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "cellplan/v1/health.pb.h"
#include "cellplan/v1/rpc.pb.h"
#include "common/rpc/client.h"
#include "echo.pb.h"
#include "tests/support/service_process.h"

namespace cellplan::rpc {
namespace {

using cellplan::test::EchoRequest;
using cellplan::test::EchoResponse;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

constexpr char kService[] = "cellplan.test.EchoService";
constexpr char kHealth[] = "cellplan.test.EchoService/Health";
constexpr char kEcho[] = "cellplan.test.EchoService/Echo";
constexpr char kEchoStream[] = "cellplan.test.EchoService/EchoStream";

EchoRequest Echo(const std::string& text, uint32_t sleep_ms = 0) {
  EchoRequest r;
  r.set_text(text);
  r.set_sleep_ms(sleep_ms);
  return r;
}

const std::string kBin = std::string(CELLPLAN_BIN_DIR) + "/cellplan-echo-server";

class EchoServerProcess : public ::testing::Test {
 protected:
  void TearDown() override {
    proc_.reset();
    others_.clear();
  }

  // Starts the server; `env` entries are NAME=VALUE added to the child's environment.
  void Start(std::vector<std::string> args, const std::vector<std::string>& env = {}) {
    proc_ = std::make_unique<testing::ServiceProcess>(kBin, args, env);
    ASSERT_TRUE(proc_->started());
  }

  void StartOnFreePort(std::vector<std::string> extra = {}) {
    proc_ = std::make_unique<testing::ServiceProcess>(testing::ServiceProcess::OnFreePort(kBin, extra));
    ASSERT_TRUE(proc_->started());
    endpoint_ = proc_->endpoint();
    WaitHealthy(endpoint_);
  }

  // The endpoint may come from the environment, so it is passed in rather than taken from proc_.
  void WaitHealthy(const std::string& endpoint) {
    ClientOptions o;
    o.endpoints = {endpoint};
    o.unavailable_after = milliseconds(200);
    Client client(o);
    const auto give_up = Clock::now() + std::chrono::seconds(10);
    Status s;
    while (Clock::now() < give_up) {
      cellplan::v1::HealthResponse h;
      s = client.Call(kHealth, cellplan::v1::HealthRequest(), &h, {milliseconds(500), true});
      if (s.ok()) return;
      if (Exited()) break;
      std::this_thread::sleep_for(milliseconds(50));
    }
    FAIL() << "echo server never became healthy on " << endpoint << ": " << s.ToString()
           << "\nlog:\n" << Log();
  }

  std::optional<int> WaitExit(milliseconds timeout) { return proc_->WaitExit(timeout); }
  bool Exited() { return proc_->Exited(); }
  void Kill() { proc_->Kill(); }
  std::string Log() const { return proc_->Log(); }
  pid_t pid() const { return proc_->pid(); }

  std::unique_ptr<Client> MakeClient() {
    ClientOptions o;
    o.endpoints = {endpoint_};
    return std::make_unique<Client>(o);
  }

  // Starts the current server as an extra replica, kept apart from proc_ (still killed in
  // TearDown); returns its pid and endpoint.
  std::pair<pid_t, std::string> StartReplica(std::vector<std::string> extra = {}) {
    StartOnFreePort(extra);
    others_.push_back(std::move(proc_));
    return {others_.back()->pid(), endpoint_};
  }

  std::unique_ptr<testing::ServiceProcess> proc_;
  std::vector<std::unique_ptr<testing::ServiceProcess>> others_;
  std::string endpoint_;
};

TEST_F(EchoServerProcess, HealthReportsServing) {
  StartOnFreePort({"--workers", "3"});
  auto client = MakeClient();
  cellplan::v1::HealthResponse h;
  ASSERT_TRUE(client->Call(kHealth, cellplan::v1::HealthRequest(), &h, {milliseconds(2000)}).ok());
  EXPECT_EQ(h.status(), cellplan::v1::HealthResponse::SERVING);
  EXPECT_EQ(h.service(), kService);
  EXPECT_EQ(h.workers(), 3u);
  EXPECT_FALSE(h.version().empty());
  // The one start-up info line names the bound endpoint.
  EXPECT_NE(Log().find("serving on " + endpoint_), std::string::npos) << Log();
}

TEST_F(EchoServerProcess, EchoAndStream) {
  StartOnFreePort();
  auto client = MakeClient();
  EchoResponse out;
  ASSERT_TRUE(client->Call(kEcho, Echo("hi"), &out, {milliseconds(2000)}).ok());
  EXPECT_EQ(out.text(), "hi");
  EchoRequest req = Echo("s");
  req.set_repeat(10);
  std::vector<uint32_t> seq;
  Status s = client->CallStream<EchoResponse>(
      kEchoStream, req, [&](const EchoResponse& r) { seq.push_back(r.sequence()); },
      {milliseconds(2000)});
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_EQ(seq.size(), 10u);
  for (uint32_t i = 0; i < 10; ++i) EXPECT_EQ(seq[i], i);
}

TEST_F(EchoServerProcess, BadFrameGetsInvalidArgument) {
  StartOnFreePort();
  zmq::context_t ctx{1};
  zmq::socket_t raw(ctx, zmq::socket_type::dealer);
  raw.set(zmq::sockopt::linger, 0);
  raw.set(zmq::sockopt::rcvtimeo, 3000);
  raw.connect(endpoint_);
  std::array<zmq::const_buffer, 2> parts = {zmq::const_buffer(), zmq::str_buffer("\xff\xfe garbage")};
  ASSERT_TRUE(zmq::send_multipart(raw, parts));
  std::vector<zmq::message_t> msgs;
  ASSERT_TRUE(zmq::recv_multipart(raw, std::back_inserter(msgs)));
  ASSERT_EQ(msgs.size(), 2u);
  cellplan::v1::ReplyEnvelope reply;
  ASSERT_TRUE(reply.ParseFromString(msgs[1].to_string()));
  EXPECT_EQ(reply.code(), cellplan::v1::INVALID_ARGUMENT);
  // Still alive and serving.
  auto client = MakeClient();
  EchoResponse out;
  EXPECT_TRUE(client->Call(kEcho, Echo("after"), &out, {milliseconds(2000)}).ok());
  EXPECT_FALSE(Exited());
}

TEST_F(EchoServerProcess, UnknownMethodIsUnimplemented) {
  StartOnFreePort();
  auto client = MakeClient();
  EchoResponse out;
  Status s = client->Call("cellplan.test.EchoService/Nope", Echo("x"), &out, {milliseconds(2000)});
  EXPECT_EQ(s.code, StatusCode::kUnimplemented);
}

TEST_F(EchoServerProcess, DeadlineExpires) {
  StartOnFreePort({"--workers", "1"});
  auto client = MakeClient();
  EchoResponse out;
  const auto t0 = Clock::now();
  Status s = client->Call(kEcho, Echo("slow", 1000), &out, {milliseconds(200)});
  EXPECT_EQ(s.code, StatusCode::kDeadlineExceeded);
  const double waited_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  EXPECT_LT(waited_ms, 800);
  // A request queued behind the slow one with a short deadline is refused by the server itself,
  // without running; the client sees DEADLINE_EXCEEDED either way.
  s = client->Call(kEcho, Echo("queued"), &out, {milliseconds(100)});
  EXPECT_EQ(s.code, StatusCode::kDeadlineExceeded);
  ASSERT_TRUE(client->Call(kEcho, Echo("later"), &out, {milliseconds(3000)}).ok());
  EXPECT_EQ(out.text(), "later");
}

// The server's in-flight count (handlers queued or running), from Health.
uint32_t InFlight(Client& client) {
  cellplan::v1::HealthResponse h;
  const Status s = client.Call(kHealth, cellplan::v1::HealthRequest(), &h, {milliseconds(1000), true});
  return s.ok() ? h.in_flight() : 9999;
}

// Waits until the server has nothing in flight; false after `timeout`.
bool WaitIdle(Client& client, milliseconds timeout) {
  const auto give_up = Clock::now() + timeout;
  while (Clock::now() < give_up) {
    if (InFlight(client) == 0) return true;
    std::this_thread::sleep_for(milliseconds(10));
  }
  return false;
}

EchoRequest UntilCancelled(uint32_t sleep_ms, uint32_t repeat = 0) {
  EchoRequest r = Echo("long", sleep_ms);
  r.set_repeat(repeat);
  r.set_until_cancelled(true);
  return r;
}

TEST_F(EchoServerProcess, ExplicitCancelEndsTheCallAndStopsTheHandler) {
  StartOnFreePort({"--workers", "2"});
  auto client = MakeClient();
  std::atomic<bool> cancel{false};
  std::thread canceller([&] {
    std::this_thread::sleep_for(milliseconds(150));
    cancel = true;
  });
  EchoResponse out;
  const auto t0 = Clock::now();
  CallOptions o{milliseconds(30000), false, &cancel};
  const Status s = client->Call(kEcho, UntilCancelled(30000), &out, o);
  canceller.join();
  EXPECT_EQ(s.code, StatusCode::kCancelled) << s.ToString();
  const double waited_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  EXPECT_LT(waited_ms, 2000);
  // The server was told: its handler (30 s otherwise) stops.
  EXPECT_TRUE(WaitIdle(*client, milliseconds(2000)));
  // Cancelled before it starts: not sent at all.
  EXPECT_EQ(client->Call(kEcho, Echo("x"), &out, o).code, StatusCode::kCancelled);
  ASSERT_TRUE(client->Call(kEcho, Echo("after"), &out, {milliseconds(3000)}).ok());
  EXPECT_EQ(out.text(), "after");
}

TEST_F(EchoServerProcess, ClientDeadlineCancelsTheServersWork) {
  StartOnFreePort({"--workers", "2"});
  auto client = MakeClient();
  EchoResponse out;
  const Status s = client->Call(kEcho, UntilCancelled(30000), &out, {milliseconds(200)});
  EXPECT_EQ(s.code, StatusCode::kDeadlineExceeded);
  EXPECT_TRUE(WaitIdle(*client, milliseconds(2000)));
  // A stream whose deadline passes: the handler stops too.
  const Status st = client->CallStream<EchoResponse>(
      kEchoStream, UntilCancelled(0, 100000), [](const EchoResponse&) {}, {milliseconds(300)});
  EXPECT_EQ(st.code, StatusCode::kDeadlineExceeded);
  EXPECT_TRUE(WaitIdle(*client, milliseconds(2000)));
  ASSERT_TRUE(client->Call(kEcho, Echo("after"), &out, {milliseconds(3000)}).ok());
}

TEST_F(EchoServerProcess, VanishedClientsStreamIsCancelled) {
  StartOnFreePort({"--workers", "2"});
  // A client in a child process starts a long stream and is killed.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ClientOptions o;
    o.endpoints = {endpoint_};
    Client c(o);
    (void)c.CallStream<EchoResponse>(kEchoStream, UntilCancelled(0, 100000),
                                     [](const EchoResponse&) {}, {milliseconds(60000)});
    _exit(0);
  }
  auto client = MakeClient();
  // Wait until the stream is running, then kill the client.
  const auto give_up = Clock::now() + std::chrono::seconds(10);
  while (InFlight(*client) == 0 && Clock::now() < give_up) std::this_thread::sleep_for(milliseconds(10));
  ASSERT_EQ(InFlight(*client), 1u);
  std::this_thread::sleep_for(milliseconds(100));
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  // The next item cannot be routed: the handler (1000 s of items otherwise) is cancelled.
  EXPECT_TRUE(WaitIdle(*client, milliseconds(3000))) << Log();
  EchoResponse out;
  ASSERT_TRUE(client->Call(kEcho, Echo("after"), &out, {milliseconds(3000)}).ok());
}

TEST_F(EchoServerProcess, TwoHundredConcurrentRequestsFromEightThreads) {
  StartOnFreePort({"--workers", "4"});
  auto client = MakeClient();
  std::atomic<int> correct{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 25; ++i) {
        const std::string text = "thread" + std::to_string(t) + "/req" + std::to_string(i);
        EchoResponse out;
        Status s = client->Call(kEcho, Echo(text, 2), &out, {milliseconds(10000)});
        if (s.ok() && out.text() == text) ++correct;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(correct.load(), 200);
}

TEST_F(EchoServerProcess, SigtermDrainsInFlightAndExitsZero) {
  StartOnFreePort();
  auto client = MakeClient();
  Status s;
  EchoResponse out;
  std::thread caller([&] { s = client->Call(kEcho, Echo("drained", 400), &out, {milliseconds(5000)}); });
  std::this_thread::sleep_for(milliseconds(150));
  ASSERT_EQ(kill(pid(), SIGTERM), 0);
  caller.join();
  EXPECT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(out.text(), "drained");
  auto status = WaitExit(milliseconds(5000));
  ASSERT_TRUE(status.has_value()) << "server did not exit after SIGTERM\n" << Log();
  EXPECT_TRUE(WIFEXITED(*status)) << Log();
  EXPECT_EQ(WEXITSTATUS(*status), 0) << Log();
}

// The gateway's "kill a path replica mid-plan": calls in flight on a replica that is SIGKILLed fail
// over at once (idempotent) instead of waiting for their deadline.
TEST_F(EchoServerProcess, KilledReplicaFailsOverImmediately) {
  auto [pid_a, ep_a] = StartReplica();
  auto [pid_b, ep_b] = StartReplica();
  ClientOptions o;
  o.endpoints = {ep_a + "," + ep_b};
  Client client(o);
  ASSERT_EQ(client.replica_count(), 2u);
  std::atomic<int> ok{0}, unavailable{0};
  std::vector<std::thread> threads;
  const auto t0 = Clock::now();
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      EchoResponse out;
      const bool idempotent = t < 2;
      Status s = client.Call(kEcho, Echo("t" + std::to_string(t), 800), &out,
                             {milliseconds(10000), idempotent});
      if (s.ok() && out.text() == "t" + std::to_string(t)) ++ok;
      if (!idempotent && s.code == StatusCode::kUnavailable) ++unavailable;
      if (idempotent) EXPECT_TRUE(s.ok()) << s.ToString();
    });
  }
  std::this_thread::sleep_for(milliseconds(200));
  kill(pid_a, SIGKILL);
  for (auto& th : threads) th.join();
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  EXPECT_LT(ms, 4000);  // far below the 10 s deadline
  EXPECT_EQ(ok + unavailable, 4);
  EXPECT_GE(ok.load(), 2);
}

// A hung replica (SIGSTOP: connection open, no answers) is found by the health probe.
TEST_F(EchoServerProcess, HungReplicaIsAbandonedAfterUnavailableAfter) {
  auto [pid_a, ep_a] = StartReplica();
  auto [pid_b, ep_b] = StartReplica();
  ClientOptions o;
  o.endpoints = {ep_a, ep_b};
  o.unavailable_after = milliseconds(400);
  Client client(o);
  EchoResponse out;
  ASSERT_TRUE(client.Call(kEcho, Echo("warm"), &out, {milliseconds(2000)}).ok());
  ASSERT_TRUE(client.Call(kEcho, Echo("warm"), &out, {milliseconds(2000)}).ok());
  kill(pid_a, SIGSTOP);
  const auto t0 = Clock::now();
  for (int i = 0; i < 4; ++i) {
    Status s = client.Call(kEcho, Echo("x" + std::to_string(i)), &out, {milliseconds(8000), true});
    EXPECT_TRUE(s.ok()) << s.ToString();
  }
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  EXPECT_LT(ms, 3000);
  kill(pid_a, SIGCONT);
}

TEST_F(EchoServerProcess, SigintExitsZero) {
  StartOnFreePort();
  ASSERT_EQ(kill(pid(), SIGINT), 0);
  auto status = WaitExit(milliseconds(5000));
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status));
  EXPECT_EQ(WEXITSTATUS(*status), 0);
}

TEST_F(EchoServerProcess, EndpointFromEnvironmentAndFlagWins) {
  const int env_port = testing::FreePort();
  endpoint_ = "tcp://127.0.0.1:" + std::to_string(env_port);
  Start({}, {"CELLPLAN_ECHO_ENDPOINT=" + endpoint_, "CELLPLAN_ECHO_WORKERS=2"});
  WaitHealthy(endpoint_);
  auto client = MakeClient();
  cellplan::v1::HealthResponse h;
  ASSERT_TRUE(client->Call(kHealth, cellplan::v1::HealthRequest(), &h, {milliseconds(2000)}).ok());
  EXPECT_EQ(h.workers(), 2u);
  Kill();

  const int flag_port = testing::FreePort();
  endpoint_ = "tcp://127.0.0.1:" + std::to_string(flag_port);
  Start({"--endpoint", endpoint_, "--workers", "5"},
        {"CELLPLAN_ECHO_ENDPOINT=tcp://127.0.0.1:" + std::to_string(env_port), "CELLPLAN_ECHO_WORKERS=2"});
  WaitHealthy(endpoint_);
  auto flag_client = MakeClient();
  ASSERT_TRUE(flag_client->Call(kHealth, cellplan::v1::HealthRequest(), &h, {milliseconds(2000)}).ok());
  EXPECT_EQ(h.workers(), 5u);
}

TEST_F(EchoServerProcess, BadFlagAndBindFailureExitNonZero) {
  Start({"--workers", "many"});
  auto status = WaitExit(milliseconds(5000));
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status));
  EXPECT_NE(WEXITSTATUS(*status), 0);

  Start({"--endpoint", "tcp://256.1.1.1:1"});
  status = WaitExit(milliseconds(5000));
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status));
  EXPECT_NE(WEXITSTATUS(*status), 0);
  EXPECT_NE(Log().find("cannot bind"), std::string::npos) << Log();
}

}  // namespace
}  // namespace cellplan::rpc
