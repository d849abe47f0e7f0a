// In-process client/server tests over loopback TCP on ephemeral ports.
#include <google/protobuf/wrappers.pb.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "cellplan/v1/health.pb.h"
#include "cellplan/v1/rpc.pb.h"
#include "common/rpc/client.h"
#include "common/rpc/server.h"

namespace cellplan::rpc {
namespace {

using google::protobuf::StringValue;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

constexpr char kService[] = "cellplan.test.Echo";
constexpr char kEcho[] = "cellplan.test.Echo/Echo";
constexpr char kStream[] = "cellplan.test.Echo/Stream";

StringValue Str(const std::string& s) {
  StringValue v;
  v.set_value(s);
  return v;
}

double MsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// Calls that said "gate:N" wait here until N such calls have arrived (over all servers), so no
// call finishes before all are dispatched.
std::atomic<int> g_gate_arrived{0};

// Echo: "sleep:N" sleeps N ms first; "gate:N" waits for N gated calls (at most 3 s); "fail:CODE"
// returns that code; otherwise echoes.
std::unique_ptr<Server> EchoServer(ServerOptions options = {}, std::atomic<int>* calls = nullptr) {
  options.service_name = kService;
  if (options.endpoint.empty()) options.endpoint = "tcp://127.0.0.1:0";
  if (options.workers == 0) options.workers = 4;
  auto server = std::make_unique<Server>(options);
  server->AddUnary<StringValue, StringValue>(
      kEcho, [calls](CallContext&, const StringValue& in, StringValue* out) {
        if (calls) ++*calls;
        const std::string& v = in.value();
        if (v.rfind("sleep:", 0) == 0) std::this_thread::sleep_for(milliseconds(std::stoi(v.substr(6))));
        if (v.rfind("gate:", 0) == 0) {
          const int n = std::stoi(v.substr(5));
          ++g_gate_arrived;
          const auto give_up = Clock::now() + std::chrono::seconds(3);
          while (g_gate_arrived.load() < n && Clock::now() < give_up) {
            std::this_thread::sleep_for(milliseconds(1));
          }
        }
        if (v.rfind("fail:", 0) == 0) {
          return Status{static_cast<StatusCode>(std::stoi(v.substr(5))), "asked to fail", "value"};
        }
        if (v == "throw-status") ThrowInvalidArgument("workpieces[3].grasp_poses[0]", "bad pose");
        if (v == "throw") throw std::runtime_error("boom");
        out->set_value(v);
        return Status::Ok();
      });
  server->AddStreaming<StringValue>(kStream, [](CallContext& ctx, const StringValue& in) {
    const int n = std::stoi(in.value());
    for (int i = 0; i < n; ++i) ctx.Write(Str("item" + std::to_string(i)));
    if (n == 3) return Status{StatusCode::kFailedPrecondition, "three is unlucky", ""};
    return Status::Ok();
  });
  server->Start();
  return server;
}

ClientOptions ClientFor(const std::vector<std::string>& endpoints) {
  ClientOptions o;
  o.endpoints = endpoints;
  o.initial_backoff = milliseconds(5);
  return o;
}

// A raw DEALER, to send what a well-behaved client never would.
struct RawPeer {
  zmq::context_t ctx{1};
  zmq::socket_t sock{ctx, zmq::socket_type::dealer};
  explicit RawPeer(const std::string& endpoint) {
    sock.set(zmq::sockopt::linger, 0);
    sock.set(zmq::sockopt::rcvtimeo, 3000);
    sock.connect(endpoint);
  }
  void Send(const std::vector<std::string>& frames) {
    std::vector<zmq::const_buffer> parts;
    for (const auto& f : frames) parts.push_back(zmq::buffer(f));
    ASSERT_TRUE(zmq::send_multipart(sock, parts));
  }
  // Returns false on timeout.
  bool Receive(cellplan::v1::ReplyEnvelope* reply) {
    std::vector<zmq::message_t> msgs;
    if (!zmq::recv_multipart(sock, std::back_inserter(msgs))) return false;
    EXPECT_EQ(msgs.size(), 2u);
    EXPECT_EQ(msgs.front().size(), 0u);
    return reply->ParseFromString(msgs.back().to_string());
  }
};

std::string RequestBytes(uint64_t id, const std::string& method, const std::string& value,
                         uint32_t deadline_ms = 0) {
  cellplan::v1::RequestEnvelope env;
  env.set_request_id(id);
  env.set_method(method);
  env.set_deadline_ms(deadline_ms);
  env.set_payload(Str(value).SerializeAsString());
  return env.SerializeAsString();
}

TEST(ClientServer, UnaryEcho) {
  auto server = EchoServer();
  Client client(ClientFor({server->bound_endpoint()}));
  EXPECT_EQ(client.replica_count(), 1u);
  StringValue out;
  Status s = client.Call(kEcho, Str("hello"), &out, {milliseconds(2000)});
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(out.value(), "hello");
}

TEST(ClientServer, CallWithoutDeadline) {
  auto server = EchoServer();
  Client client(ClientFor({server->bound_endpoint()}));
  StringValue out;
  ASSERT_TRUE(client.Call(kEcho, Str("sleep:50"), &out).ok());
  EXPECT_EQ(out.value(), "sleep:50");
}

TEST(ClientServer, WrongCallKindIsFailedPrecondition) {
  auto server = EchoServer();
  Client client(ClientFor({server->bound_endpoint()}));
  StringValue out;
  Status s = client.Call(kStream, Str("3"), &out, {milliseconds(2000)});
  EXPECT_EQ(s.code, StatusCode::kFailedPrecondition) << s.ToString();
  s = client.CallStreamRaw(kEcho, Str("x"), [](const std::string&) {}, {milliseconds(2000)});
  EXPECT_EQ(s.code, StatusCode::kFailedPrecondition) << s.ToString();
  // The client is still fine afterwards.
  ASSERT_TRUE(client.Call(kEcho, Str("ok"), &out, {milliseconds(2000)}).ok());
}

TEST(ClientServer, HealthIsBuiltIn) {
  ServerOptions o;
  o.workers = 3;
  o.version = "9.9.9";
  auto server = EchoServer(o);
  Client client(ClientFor({server->bound_endpoint()}));
  cellplan::v1::HealthResponse h;
  Status s = client.Call(std::string(kService) + "/Health", cellplan::v1::HealthRequest(), &h,
                         {milliseconds(2000)});
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(h.status(), cellplan::v1::HealthResponse::SERVING);
  EXPECT_EQ(h.service(), kService);
  EXPECT_EQ(h.version(), "9.9.9");
  EXPECT_EQ(h.workers(), 3u);
  EXPECT_EQ(h.in_flight(), 0u);
  EXPECT_GE(h.uptime_s(), 0.0);
}

TEST(ClientServer, HealthAnsweredWhileAllWorkersBusy) {
  ServerOptions o;
  o.workers = 1;
  auto server = EchoServer(o);
  Client client(ClientFor({server->bound_endpoint()}));
  std::thread busy([&] {
    StringValue out;
    client.Call(kEcho, Str("sleep:800"), &out, {milliseconds(3000)});
  });
  std::this_thread::sleep_for(milliseconds(100));
  cellplan::v1::HealthResponse h;
  const auto t0 = Clock::now();
  ASSERT_TRUE(client.Call(std::string(kService) + "/Health", cellplan::v1::HealthRequest(), &h,
                          {milliseconds(2000)}).ok());
  EXPECT_LT(MsSince(t0), 500);
  EXPECT_EQ(h.in_flight(), 1u);
  busy.join();
}

TEST(ClientServer, HandlerErrorsBecomeStatuses) {
  auto server = EchoServer();
  Client client(ClientFor({server->bound_endpoint()}));
  StringValue out;
  out.set_value("untouched");
  Status s = client.Call(kEcho, Str("throw-status"), &out, {milliseconds(2000)});
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(s.field, "workpieces[3].grasp_poses[0]");
  EXPECT_EQ(s.message, "bad pose");
  EXPECT_EQ(out.value(), "untouched");
  s = client.Call(kEcho, Str("throw"), &out, {milliseconds(2000)});
  EXPECT_EQ(s.code, StatusCode::kInternal);
  EXPECT_NE(s.message.find("boom"), std::string::npos);
  s = client.Call(kEcho, Str("fail:9"), &out, {milliseconds(2000)});
  EXPECT_EQ(s.code, StatusCode::kFailedPrecondition);
}

TEST(ClientServer, UnparsablePayloadIsInvalidArgument) {
  auto server = EchoServer();
  RawPeer peer(server->bound_endpoint());
  cellplan::v1::RequestEnvelope env;
  env.set_request_id(11);
  env.set_method(kEcho);
  env.set_payload(std::string("\xff\xff\xff", 3));
  peer.Send({"", env.SerializeAsString()});
  cellplan::v1::ReplyEnvelope reply;
  ASSERT_TRUE(peer.Receive(&reply));
  EXPECT_EQ(reply.request_id(), 11u);
  EXPECT_EQ(reply.code(), cellplan::v1::INVALID_ARGUMENT);
  EXPECT_EQ(reply.field(), "payload");
}

TEST(ClientServer, StreamingDeliversItemsInOrderThenStatus) {
  auto server = EchoServer();
  Client client(ClientFor({server->bound_endpoint()}));
  std::vector<std::string> items;
  Status s = client.CallStream<StringValue>(
      kStream, Str("5"), [&](const StringValue& v) { items.push_back(v.value()); },
      {milliseconds(2000)});
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(items, (std::vector<std::string>{"item0", "item1", "item2", "item3", "item4"}));
  items.clear();
  s = client.CallStream<StringValue>(
      kStream, Str("3"), [&](const StringValue& v) { items.push_back(v.value()); },
      {milliseconds(2000)});
  EXPECT_EQ(s.code, StatusCode::kFailedPrecondition);
  EXPECT_EQ(items.size(), 3u);
}

TEST(ClientServer, StreamingWireFormat) {
  auto server = EchoServer();
  RawPeer peer(server->bound_endpoint());
  peer.Send({"", RequestBytes(21, kStream, "2")});
  cellplan::v1::ReplyEnvelope r;
  ASSERT_TRUE(peer.Receive(&r));
  EXPECT_EQ(r.kind(), cellplan::v1::STREAM_ITEM);
  EXPECT_EQ(r.sequence(), 0u);
  EXPECT_EQ(r.request_id(), 21u);
  ASSERT_TRUE(peer.Receive(&r));
  EXPECT_EQ(r.kind(), cellplan::v1::STREAM_ITEM);
  EXPECT_EQ(r.sequence(), 1u);
  ASSERT_TRUE(peer.Receive(&r));
  EXPECT_EQ(r.kind(), cellplan::v1::STREAM_END);
  EXPECT_EQ(r.code(), cellplan::v1::OK);
}

TEST(ClientServer, ClientDeadlineExpiresWhileServerIsSilent) {
  auto server = EchoServer();
  Client client(ClientFor({server->bound_endpoint()}));
  StringValue out;
  const auto t0 = Clock::now();
  Status s = client.Call(kEcho, Str("sleep:600"), &out, {milliseconds(100)});
  EXPECT_EQ(s.code, StatusCode::kDeadlineExceeded);
  EXPECT_LT(MsSince(t0), 450);
  // The late reply is dropped; the next call gets its own answer.
  std::this_thread::sleep_for(milliseconds(600));
  ASSERT_TRUE(client.Call(kEcho, Str("next"), &out, {milliseconds(2000)}).ok());
  EXPECT_EQ(out.value(), "next");
}

TEST(ClientServer, ExpiredInQueueIsNotRun) {
  ServerOptions o;
  o.workers = 1;
  std::atomic<int> calls{0};
  auto server = EchoServer(o, &calls);
  RawPeer peer(server->bound_endpoint());
  peer.Send({"", RequestBytes(1, kEcho, "sleep:300")});
  peer.Send({"", RequestBytes(2, kEcho, "queued", 50)});
  cellplan::v1::ReplyEnvelope r1, r2;
  ASSERT_TRUE(peer.Receive(&r1));
  ASSERT_TRUE(peer.Receive(&r2));
  if (r1.request_id() == 2) std::swap(r1, r2);
  EXPECT_EQ(r1.code(), cellplan::v1::OK);
  EXPECT_EQ(r2.request_id(), 2u);
  EXPECT_EQ(r2.code(), cellplan::v1::DEADLINE_EXCEEDED);
  EXPECT_EQ(calls.load(), 1);
}

TEST(ClientServer, UnknownMethodIsUnimplemented) {
  auto server = EchoServer();
  Client client(ClientFor({server->bound_endpoint()}));
  StringValue out;
  Status s = client.Call("cellplan.test.Echo/Nope", Str("x"), &out, {milliseconds(2000)});
  EXPECT_EQ(s.code, StatusCode::kUnimplemented);
  EXPECT_NE(s.message.find("Nope"), std::string::npos);
}

TEST(ClientServer, MalformedFramesGetInvalidArgumentAndServerKeepsServing) {
  auto server = EchoServer();
  RawPeer peer(server->bound_endpoint());
  cellplan::v1::ReplyEnvelope r;
  peer.Send({"garbage without a delimiter"});
  ASSERT_TRUE(peer.Receive(&r));
  EXPECT_EQ(r.code(), cellplan::v1::INVALID_ARGUMENT);
  peer.Send({"", std::string("\xff\xff\xff\xff", 4)});
  ASSERT_TRUE(peer.Receive(&r));
  EXPECT_EQ(r.code(), cellplan::v1::INVALID_ARGUMENT);
  EXPECT_EQ(r.field(), "envelope");
  peer.Send({"", "a", "b", "c"});
  ASSERT_TRUE(peer.Receive(&r));
  EXPECT_EQ(r.code(), cellplan::v1::INVALID_ARGUMENT);
  peer.Send({""});
  ASSERT_TRUE(peer.Receive(&r));
  EXPECT_EQ(r.code(), cellplan::v1::INVALID_ARGUMENT);
  // Framing wrong but the envelope parses: the reply still carries the request id.
  peer.Send({RequestBytes(77, kEcho, "x")});
  ASSERT_TRUE(peer.Receive(&r));
  EXPECT_EQ(r.code(), cellplan::v1::INVALID_ARGUMENT);
  EXPECT_EQ(r.request_id(), 77u);
  peer.Send({"", RequestBytes(78, kEcho, "still here")});
  ASSERT_TRUE(peer.Receive(&r));
  EXPECT_EQ(r.code(), cellplan::v1::OK);
  EXPECT_EQ(r.request_id(), 78u);
}

TEST(ClientServer, OversizedPayload) {
  ServerOptions o;
  o.max_payload_bytes = 1u << 20;
  auto server = EchoServer(o);
  ClientOptions co = ClientFor({server->bound_endpoint()});
  co.max_payload_bytes = 8u << 20;
  Client client(co);
  StringValue out;
  // Just over the server's limit: read and refused.
  Status s = client.Call(kEcho, Str(std::string((3u << 19), 'x')), &out, {milliseconds(3000)});
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_EQ(s.field, "payload");
  // Far over it: libzmq drops the connection (ZMQ_MAXMSGSIZE) instead of buffering it; the
  // server keeps serving everyone.
  {
    RawPeer peer(server->bound_endpoint());
    peer.sock.set(zmq::sockopt::rcvtimeo, 300);
    peer.Send({"", RequestBytes(5, kEcho, std::string(6u << 20, 'y'))});
    cellplan::v1::ReplyEnvelope r;
    EXPECT_FALSE(peer.Receive(&r));
  }
  ASSERT_TRUE(client.Call(kEcho, Str("small"), &out, {milliseconds(2000)}).ok());
  // The client refuses to send over its own limit.
  ClientOptions tiny = ClientFor({server->bound_endpoint()});
  tiny.max_payload_bytes = 1024;
  Client small_client(tiny);
  s = small_client.Call(kEcho, Str(std::string(2048, 'z')), &out, {milliseconds(2000)});
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted);
}

// A server whose handler answers UNAVAILABLE the first `failures` times.
std::unique_ptr<Server> FlakyServer(std::atomic<int>* calls, int failures) {
  ServerOptions o;
  o.service_name = kService;
  o.endpoint = "tcp://127.0.0.1:0";
  o.workers = 2;
  auto server = std::make_unique<Server>(o);
  server->AddUnary<StringValue, StringValue>(
      kEcho, [calls, failures](CallContext&, const StringValue& in, StringValue* out) {
        if (calls->fetch_add(1) < failures) return Status{StatusCode::kUnavailable, "warming up", ""};
        if (in.value() == "precondition") return Status{StatusCode::kFailedPrecondition, "no", ""};
        out->set_value(in.value());
        return Status::Ok();
      });
  server->Start();
  return server;
}

TEST(ClientServer, RetriesUnavailableOnlyForIdempotentCalls) {
  std::atomic<int> calls{0};
  auto server = FlakyServer(&calls, 2);
  Client client(ClientFor({server->bound_endpoint()}));
  StringValue out;
  Status s = client.Call(kEcho, Str("x"), &out, {milliseconds(3000), /*idempotent=*/false});
  EXPECT_EQ(s.code, StatusCode::kUnavailable);
  EXPECT_EQ(calls.load(), 1);
  calls = 0;
  s = client.Call(kEcho, Str("x"), &out, {milliseconds(3000), /*idempotent=*/true});
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(calls.load(), 3);
  // Other codes are never retried.
  calls = 2;
  s = client.Call(kEcho, Str("precondition"), &out, {milliseconds(3000), true});
  EXPECT_EQ(s.code, StatusCode::kFailedPrecondition);
  EXPECT_EQ(calls.load(), 3);
}

TEST(ClientServer, RetriesStopAtMaxAttempts) {
  std::atomic<int> calls{0};
  auto server = FlakyServer(&calls, 100);
  ClientOptions o = ClientFor({server->bound_endpoint()});
  o.max_attempts = 3;
  Client client(o);
  StringValue out;
  EXPECT_EQ(client.Call(kEcho, Str("x"), &out, {milliseconds(3000), true}).code,
            StatusCode::kUnavailable);
  EXPECT_EQ(calls.load(), 3);
}

TEST(ClientServer, ManyThreadsManyCallsInFlight) {
  auto server = EchoServer();
  Client client(ClientFor({server->bound_endpoint()}));
  std::atomic<int> ok{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 50; ++i) {
        const std::string v = "t" + std::to_string(t) + "-" + std::to_string(i);
        StringValue out;
        if (client.Call(kEcho, Str(v), &out, {milliseconds(5000)}).ok() && out.value() == v) ++ok;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(ok.load(), 400);
}

TEST(ClientServer, SpreadsCallsOverReplicasLeastInFlightFirst) {
  std::atomic<int> a_calls{0}, b_calls{0};
  g_gate_arrived = 0;
  auto a = EchoServer({}, &a_calls);
  auto b = EchoServer({}, &b_calls);
  Client client(ClientFor({a->bound_endpoint() + "," + b->bound_endpoint()}));
  EXPECT_EQ(client.replica_count(), 2u);
  std::vector<std::thread> threads;
  std::atomic<int> ok{0};
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&] {
      StringValue out;
      ok += client.Call(kEcho, Str("gate:8"), &out, {milliseconds(5000)}).ok();
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(ok.load(), 8);
  // Eight calls in flight at once over two replicas (4 workers each): least in-flight puts four
  // on each.
  EXPECT_EQ(a_calls.load(), 4);
  EXPECT_EQ(b_calls.load(), 4);
}

TEST(ClientServer, StoppedReplicaFailsInFlightCallsFastAndIdempotentOnesMoveOn) {
  std::atomic<int> a_calls{0}, b_calls{0};
  ServerOptions slow;
  slow.drain_timeout = milliseconds(0);  // stopping abandons in-flight work, like a crash
  auto a = EchoServer(slow, &a_calls);
  auto b = EchoServer({}, &b_calls);
  Client client(ClientFor({a->bound_endpoint(), b->bound_endpoint()}));
  std::atomic<int> idempotent_ok{0}, other_ok{0}, unavailable{0};
  std::vector<std::thread> threads;
  const auto t0 = Clock::now();
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      StringValue out;
      const bool idempotent = t % 2 == 0;
      // Slow everywhere, so the calls on A are still running when A goes away.
      Status s = client.Call(kEcho, Str("sleep:1000"), &out, {milliseconds(8000), idempotent});
      if (s.ok()) ++(idempotent ? idempotent_ok : other_ok);
      if (s.code == StatusCode::kUnavailable) ++unavailable;
      EXPECT_TRUE(s.ok() || (!idempotent && s.code == StatusCode::kUnavailable)) << s.ToString();
    });
  }
  std::this_thread::sleep_for(milliseconds(300));
  EXPECT_EQ(a_calls.load(), 2);
  a->Shutdown();
  for (auto& th : threads) th.join();
  // Idempotent calls that were on A moved to B; non-idempotent ones on A failed UNAVAILABLE.
  // Nobody waited for the 8 s deadline.
  EXPECT_LT(MsSince(t0), 4000);
  EXPECT_EQ(idempotent_ok.load(), 2);
  EXPECT_EQ(idempotent_ok + other_ok + unavailable, 4);
  // B ran its own two calls plus every idempotent call that had been on A.
  EXPECT_EQ(b_calls.load() + unavailable.load(), 4);
}

TEST(ClientServer, HungReplicaIsDetectedByHealthProbe) {
  // A ROUTER that reads requests and never answers: a hung (e.g. SIGSTOPped) process.
  zmq::context_t ctx{1};
  zmq::socket_t silent(ctx, zmq::socket_type::router);
  silent.set(zmq::sockopt::linger, 0);
  silent.bind("tcp://127.0.0.1:*");
  const std::string silent_ep = silent.get(zmq::sockopt::last_endpoint);
  ClientOptions o = ClientFor({silent_ep});
  o.unavailable_after = milliseconds(300);
  {
    Client client(o);
    StringValue out;
    const auto t0 = Clock::now();
    Status s = client.Call(kEcho, Str("x"), &out, {milliseconds(5000)});
    EXPECT_EQ(s.code, StatusCode::kUnavailable) << s.ToString();
    EXPECT_LT(MsSince(t0), 1500);
  }
  // With a healthy replica beside it, idempotent calls all succeed.
  auto good = EchoServer();
  o.endpoints = {silent_ep, good->bound_endpoint()};
  Client client(o);
  for (int i = 0; i < 4; ++i) {
    StringValue out;
    Status s = client.Call(kEcho, Str("y"), &out, {milliseconds(5000), true});
    EXPECT_TRUE(s.ok()) << s.ToString();
  }
}

TEST(ClientServer, NothingListeningIsUnavailableBeforeTheDeadline) {
  std::string ep;
  {
    auto gone = EchoServer();
    ep = gone->bound_endpoint();
  }
  ClientOptions o = ClientFor({ep});
  o.unavailable_after = milliseconds(200);
  Client client(o);
  StringValue out;
  const auto t0 = Clock::now();
  EXPECT_EQ(client.Call(kEcho, Str("x"), &out, {milliseconds(5000)}).code, StatusCode::kUnavailable);
  EXPECT_LT(MsSince(t0), 1500);
}

TEST(ClientServer, ClientConnectsToServerStartedLater) {
  std::string ep;
  {
    auto probe = EchoServer();
    ep = probe->bound_endpoint();
  }
  Client client(ClientFor({ep}));
  ServerOptions o;
  o.endpoint = ep;
  std::unique_ptr<Server> server;
  std::thread starter([&] {
    std::this_thread::sleep_for(milliseconds(200));
    server = EchoServer(o);
  });
  StringValue out;
  Status s = client.Call(kEcho, Str("late"), &out, {milliseconds(4000), true});
  starter.join();
  EXPECT_TRUE(s.ok()) << s.ToString();
}

TEST(ClientServer, ShutdownFinishesInFlightWork) {
  auto server = EchoServer();
  Client client(ClientFor({server->bound_endpoint()}));
  Status s;
  StringValue out;
  std::thread caller([&] { s = client.Call(kEcho, Str("sleep:300"), &out, {milliseconds(3000)}); });
  std::this_thread::sleep_for(milliseconds(100));
  EXPECT_EQ(server->in_flight(), 1u);
  server->Shutdown();
  caller.join();
  EXPECT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(out.value(), "sleep:300");
}

TEST(ClientServer, BindFailureThrows) {
  auto a = EchoServer();
  ServerOptions o;
  o.service_name = kService;
  o.endpoint = a->bound_endpoint();
  Server b(o);
  EXPECT_THROW(b.Start(), std::runtime_error);
}

TEST(ClientServer, ThrowingStreamCallbackLeavesClientUsable) {
  auto server = EchoServer();
  Client client(ClientFor({server->bound_endpoint()}));
  EXPECT_THROW(client.CallStreamRaw(kStream, Str("4"),
                                    [](const std::string&) { throw std::runtime_error("stop"); },
                                    {milliseconds(2000)}),
               std::runtime_error);
  StringValue out;
  EXPECT_TRUE(client.Call(kEcho, Str("ok"), &out, {milliseconds(2000)}).ok());
}

TEST(ClientServer, HostNameEndpointIsResolvedAndReResolved) {
  auto server = EchoServer();
  const std::string ep = server->bound_endpoint();  // tcp://127.0.0.1:PORT
  ClientOptions o = ClientFor({"tcp://localhost:" + ep.substr(ep.rfind(':') + 1)});
  o.re_resolve_interval = milliseconds(10);
  Client client(o);
  EXPECT_EQ(client.replica_count(), 1u);
  for (int i = 0; i < 20; ++i) {
    StringValue out;
    ASSERT_TRUE(client.Call(kEcho, Str("sleep:5"), &out, {milliseconds(2000)}).ok());
  }
  // Re-resolution ran many times and found the same single address.
  EXPECT_EQ(client.replica_count(), 1u);
}

TEST(ClientServer, NoEndpointsIsUnavailable) {
  Client client(ClientOptions{});
  StringValue out;
  EXPECT_EQ(client.Call(kEcho, Str("x"), &out).code, StatusCode::kUnavailable);
}

}  // namespace
}  // namespace cellplan::rpc
