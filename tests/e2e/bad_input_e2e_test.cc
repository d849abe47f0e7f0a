// Garbage against every service and the gateway: each gets a clear error (or a correct answer),
// and every service still answers Health afterwards.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "cellplan/v1/gateway.pb.h"
#include "cellplan/v1/health.pb.h"
#include "cellplan/v1/ik.pb.h"
#include "cellplan/v1/path.pb.h"
#include "cellplan/v1/rpc.pb.h"
#include "cellplan/v1/sequencing.pb.h"
#include "common/config/cell_file.h"
#include "common/rpc/client.h"
#include "tests/e2e/cluster.h"

namespace cellplan::e2e {
namespace {

using namespace std::chrono_literals;

struct Target {
  std::string process;  // launcher name
  std::string service;  // cellplan.v1.X
  std::string method;   // a real method of it
};

const std::vector<Target>& Targets() {
  static const std::vector<Target> t{
      {"gateway", "cellplan.v1.Gateway", "cellplan.v1.Gateway/Plan"},
      {"ik-0", "cellplan.v1.IkService", "cellplan.v1.IkService/SolveWorkpieces"},
      {"seq", "cellplan.v1.SequencingService", "cellplan.v1.SequencingService/Sequence"},
      {"path-0", "cellplan.v1.PathService", "cellplan.v1.PathService/PlanSegment"}};
  return t;
}

class BadInputE2E : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(cluster_.started()) << cluster_.launch_log(); }

  // Sends raw frames on a fresh DEALER; returns the decoded replies received within `wait`
  // (the last one of a stream, or the only one).
  std::optional<v1::ReplyEnvelope> SendRaw(const std::string& endpoint,
                                           const std::vector<std::string>& frames,
                                           std::chrono::milliseconds wait = 3000ms) {
    zmq::socket_t s(ctx_, zmq::socket_type::dealer);
    s.set(zmq::sockopt::linger, 0);
    s.connect(endpoint);
    for (size_t i = 0; i < frames.size(); ++i) {
      s.send(zmq::buffer(frames[i]), i + 1 < frames.size() ? zmq::send_flags::sndmore
                                                           : zmq::send_flags::none);
    }
    std::optional<v1::ReplyEnvelope> last;
    const auto deadline = std::chrono::steady_clock::now() + wait;
    while (std::chrono::steady_clock::now() < deadline) {
      zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, 50ms);
      if (!(item.revents & ZMQ_POLLIN)) continue;
      std::vector<zmq::message_t> parts;
      (void)zmq::recv_multipart(s, std::back_inserter(parts));
      v1::ReplyEnvelope reply;
      if (!parts.empty() && reply.ParseFromArray(parts.back().data(), parts.back().size())) {
        last = reply;
        if (reply.kind() != v1::STREAM_ITEM) return last;
      }
    }
    return last;
  }

  static std::string Envelope(const std::string& method, const std::string& payload,
                              uint64_t id = 7) {
    v1::RequestEnvelope env;
    env.set_request_id(id);
    env.set_method(method);
    env.set_deadline_ms(10000);
    env.set_payload(payload);
    return env.SerializeAsString();
  }

  void ExpectAllHealthy() {
    for (const auto& t : Targets()) {
      rpc::Client client({.endpoints = {cluster_.endpoint(t.process)}});
      v1::HealthResponse health;
      const Status s = client.Call(t.service + "/Health", v1::HealthRequest(), &health,
                                   {.deadline = 5000ms, .idempotent = true});
      EXPECT_TRUE(s.ok()) << t.process << ": " << s.ToString();
      EXPECT_EQ(health.status(), v1::HealthResponse::SERVING) << t.process;
    }
  }

  Cluster cluster_;
  zmq::context_t ctx_;
};

TEST_F(BadInputE2E, GarbageFramesGetClearErrorsAndEveryoneStaysUp) {
  std::mt19937 rng(99);
  std::string random_bytes(4096, '\0');
  for (char& c : random_bytes) c = static_cast<char>(rng() & 0xff);
  v1::SequenceRequest wrong_type;
  wrong_type.add_workpieces()->set_id(std::string(200, 'x'));
  wrong_type.mutable_start()->add_q(1.0);
  std::string real_request;
  {
    v1::SolveWorkpiecesRequest r;
    r.mutable_robot()->set_preset("ur5");
    r.add_workpieces()->set_id(std::string(300, 'w'));
    real_request = r.SerializeAsString();
  }
  const std::string truncated = real_request.substr(0, real_request.size() - 50);

  for (const auto& t : Targets()) {
    SCOPED_TRACE(t.process);
    const std::string ep = cluster_.endpoint(t.process);
    // Random bytes where the envelope should be.
    auto r = SendRaw(ep, {"", random_bytes});
    ASSERT_TRUE(r.has_value()) << "no answer to random bytes";
    EXPECT_EQ(r->code(), v1::INVALID_ARGUMENT) << r->message();
    EXPECT_EQ(r->field(), "envelope");
    // An empty envelope frame parses as an envelope without a method.
    r = SendRaw(ep, {"", ""});
    ASSERT_TRUE(r.has_value()) << "no answer to an empty envelope";
    EXPECT_EQ(r->code(), v1::INVALID_ARGUMENT) << r->message();
    EXPECT_EQ(r->field(), "method");
    // No envelope frame at all: the framing is wrong.
    r = SendRaw(ep, {""});
    ASSERT_TRUE(r.has_value()) << "no answer to a message without an envelope";
    EXPECT_EQ(r->code(), v1::INVALID_ARGUMENT) << r->message();
    EXPECT_EQ(r->field(), "frames");
    // A truncated protobuf payload.
    r = SendRaw(ep, {"", Envelope(t.method, truncated)});
    ASSERT_TRUE(r.has_value()) << "no answer to a truncated payload";
    EXPECT_EQ(r->code(), v1::INVALID_ARGUMENT) << r->message();
    // The wrong message type for the method: it parses or not, and either way is refused as
    // INVALID_ARGUMENT naming a field.
    r = SendRaw(ep, {"", Envelope(t.method, wrong_type.SerializeAsString())});
    ASSERT_TRUE(r.has_value()) << "no answer to the wrong message type";
    EXPECT_EQ(r->code(), v1::INVALID_ARGUMENT) << r->message();
    EXPECT_FALSE(r->field().empty()) << r->message();
    // An unknown method.
    r = SendRaw(ep, {"", Envelope(t.service + "/NoSuchMethod", "")});
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->code(), v1::UNIMPLEMENTED);
  }
  ExpectAllHealthy();
}

TEST_F(BadInputE2E, HundredMebibytePayloadIsRefused) {
  const std::string huge(100u << 20, 'x');
  for (const auto& t : Targets()) {
    SCOPED_TRACE(t.process);
    const auto r = SendRaw(cluster_.endpoint(t.process), {"", Envelope(t.method, huge)}, 10000ms);
    ASSERT_TRUE(r.has_value()) << "no answer to a 100 MiB payload";
    EXPECT_EQ(r->code(), v1::RESOURCE_EXHAUSTED) << r->message();
  }
  ExpectAllHealthy();
}

TEST_F(BadInputE2E, NonFinitePosesNameTheField) {
  v1::SolveWorkpiecesRequest req;
  req.mutable_robot()->set_preset("ur5");
  auto* wp = req.add_workpieces();
  wp->set_id("a");
  auto* pose = wp->add_grasp_poses();
  for (int i = 0; i < 16; ++i) pose->add_m(i % 5 == 0 ? 1.0 : 0.0);
  pose->set_m(3, std::nan(""));
  auto* put = wp->add_putaway_poses();
  for (int i = 0; i < 16; ++i) put->add_m(i % 5 == 0 ? 1.0 : 0.0);
  put->set_m(7, INFINITY);
  rpc::Client ik({.endpoints = {cluster_.endpoint("ik-0")}});
  v1::SolveWorkpiecesResponse resp;
  const Status s = ik.Call("cellplan.v1.IkService/SolveWorkpieces", req, &resp, {.deadline = 5000ms});
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_NE(s.field.find("workpieces[0].grasp_poses[0]"), std::string::npos) << s.ToString();

  // The same through the client: a NaN in a text task is exit 2 naming the line.
  const std::string dir = MakeTempDir("cellplan-bad");
  RunResult gen = cluster_.Client({"gen-task", "--workpieces", "2", "--seed", "5", "--format", "txt"});
  ASSERT_EQ(gen.exit_code, 0);
  std::string task = gen.out;
  const size_t line3 = task.find('\n', task.find('\n') + 1) + 1;
  task.replace(line3, task.find_first_of("\t ", line3) - line3, "nan");
  WriteFile(dir + "/nan.txt", task);
  const RunResult r = cluster_.Client({"plan", "--cell", SourceDir() + "/deploy/demo/cell.yaml",
                                       "--task", dir + "/nan.txt", "--out", dir + "/p.json"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("line 3"), std::string::npos) << r.err;
  ExpectAllHealthy();
}

TEST_F(BadInputE2E, EmptyAndHugeTasksGetAnAnswer) {
  const std::string dir = MakeTempDir("cellplan-bad");
  // Empty task: only the start and end configurations.
  WriteFile(dir + "/empty.txt",
            "1.5708\t-1.5708\t1.5708\t-1.5708\t-1.5708\t0\n1.5708\t-1.5708\t1.5708\t-1.5708\t-1.5708\t0\n");
  RunResult r = cluster_.Client({"plan", "--cell", SourceDir() + "/deploy/demo/cell.yaml", "--task",
                                 dir + "/empty.txt", "--out", dir + "/empty.json"});
  // Nothing to pick is a valid task: the plan is the one move from start to end.
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(ReadFile(dir + "/empty.json").empty());
  // 1,000 workpieces: the 40-slot demo task repeated.
  RunResult gen = cluster_.Client({"gen-task", "--workpieces", "40", "--seed", "6", "--format", "txt"});
  ASSERT_EQ(gen.exit_code, 0);
  std::istringstream in(gen.out);
  std::string start, end, line;
  std::getline(in, start);
  std::getline(in, end);
  std::vector<std::string> pairs;
  while (std::getline(in, line)) pairs.push_back(line);
  std::string huge = start + "\n" + end + "\n";
  for (int i = 0; i < 1000; ++i) huge += pairs[(2 * i) % pairs.size()] + "\n" + pairs[(2 * i + 1) % pairs.size()] + "\n";
  WriteFile(dir + "/huge.txt", huge);
  const auto t0 = std::chrono::steady_clock::now();
  r = cluster_.Client({"plan", "--cell", SourceDir() + "/deploy/demo/cell.yaml", "--task",
                       dir + "/huge.txt", "--out", dir + "/huge.json", "--deadline-ms", "30000"},
                      60s);
  EXPECT_FALSE(r.timed_out);
  // Over the gateway's 200-workpiece cap: refused at once, before any service is called.
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_NE(r.err.find("RESOURCE_EXHAUSTED"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("task.workpieces"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at most 200"), std::string::npos) << r.err;
  ExpectAllHealthy();
  // And a good plan right after.
  WriteFile(dir + "/ten.txt", cluster_.Client({"gen-task", "--workpieces", "10", "--seed", "6", "--format", "txt"}).out);
  r = cluster_.Client({"plan", "--cell", SourceDir() + "/deploy/demo/cell.yaml", "--task",
                       dir + "/ten.txt", "--out", dir + "/ten.json", "--deadline-ms", "30000"}, 60s);
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace cellplan::e2e

namespace cellplan::e2e {
namespace {

// The budget rule and the caps through the real gateway: the exact code, then a good plan.
TEST_F(BadInputE2E, PlanBudgetsAndCapsGetTheirExactCode) {
  const config::CellFile cell = config::LoadCellFile(SourceDir() + "/deploy/demo/cell.yaml");
  auto base = [&] {
    v1::PlanRequest req;
    *req.mutable_robot() = cell.robot;
    *req.mutable_cell() = cell.cell;
    for (double q : {1.5708, -1.5708, 1.5708, -1.5708, -1.5708, 0.0}) {
      req.mutable_task()->mutable_start()->add_q(q);
      req.mutable_task()->mutable_end()->add_q(q);
    }
    return req;
  };
  rpc::Client gw({.endpoints = {cluster_.gateway()}});
  auto plan = [&](const v1::PlanRequest& req) {
    return gw.CallStream<v1::PlanEvent>("cellplan.v1.Gateway/Plan", req, [](const v1::PlanEvent&) {},
                                        {.deadline = 10000ms});
  };
  for (double b : {std::nan(""), static_cast<double>(INFINITY), -1.0, 1e300}) {
    SCOPED_TRACE(b);
    v1::PlanRequest req = base();
    req.mutable_options()->set_segment_budget_ms(b);
    Status s = plan(req);
    EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << s.ToString();
    EXPECT_EQ(s.field, "options.segment_budget_ms");
    req = base();
    req.mutable_options()->set_sequencing_budget_ms(b);
    s = plan(req);
    EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << s.ToString();
    EXPECT_EQ(s.field, "options.sequencing_budget_ms");
  }
  v1::PlanRequest sym = base();
  auto* w = sym.mutable_task()->add_workpieces();
  w->set_id("round");
  w->set_symmetry(360);
  for (int k = 0; k < 200; ++k) {
    auto* g = w->add_grasp_poses();
    auto* p = w->add_putaway_poses();
    for (int i = 0; i < 16; ++i) {
      g->add_m(i % 5 == 0 ? 1.0 : 0.0);
      p->add_m(i % 5 == 0 ? 1.0 : 0.0);
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Status s = plan(sym);
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_EQ(s.field, "task.workpieces");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  ExpectAllHealthy();
  // A good plan is still answered.
  const std::string dir = MakeTempDir("cellplan-bad");
  WriteFile(dir + "/five.txt", cluster_.Client({"gen-task", "--workpieces", "5", "--seed", "8", "--format", "txt"}).out);
  const RunResult r = cluster_.Client({"plan", "--cell", SourceDir() + "/deploy/demo/cell.yaml", "--task",
                                       dir + "/five.txt", "--out", dir + "/five.json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace cellplan::e2e
