// Starts the real cellplan-gateway process against in-process stand-ins for the IK, sequencing
// and path services (real rpc::Server instances), and checks the Plan stream over the wire, Health,
// and the `cellplan` client's exit codes. The path stand-in answers PlanSegment only: a path service
// without LocateConfigs (UNIMPLEMENTED) must still get complete plans.
#include <gtest/gtest.h>
#include <signal.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "cellplan/v1/gateway.pb.h"
#include "cellplan/v1/health.pb.h"
#include "cellplan/v1/ik.pb.h"
#include "cellplan/v1/path.pb.h"
#include "cellplan/v1/sequencing.pb.h"
#include "common/rpc/client.h"
#include "common/rpc/server.h"
#include "tests/support/service_process.h"

extern char** environ;

namespace cellplan {
namespace {

namespace pb = cellplan::v1;
using namespace std::chrono_literals;

pid_t Spawn(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

int RunToExit(const std::vector<std::string>& args, const std::string& log) {
  pid_t pid = Spawn(args, log);
  if (pid < 0) return -1;
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

pb::JointConfig Q(double a, double b) {
  pb::JointConfig q;
  for (double v : {a, b, 0.0, 0.0, 0.0, 0.0}) q.add_q(v);
  return q;
}

class GatewayContract : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ik_ = Start("cellplan.v1.IkService", [](rpc::Server& s) {
      s.AddUnary<pb::SolveWorkpiecesRequest, pb::SolveWorkpiecesResponse>(
          "cellplan.v1.IkService/SolveWorkpieces",
          [](rpc::CallContext&, const pb::SolveWorkpiecesRequest& req, pb::SolveWorkpiecesResponse* resp) {
            for (const auto& w : req.workpieces()) {
              auto* out = resp->add_workpieces();
              out->set_id(w.id());
              const double x = w.grasp_poses(0).m(3);
              if (x > 10) {  // the test's "unreachable" workpiece
                out->set_reason("out of reach");
                continue;
              }
              out->set_feasible(true);
              *out->add_grasp()->mutable_config() = Q(x, -0.5);
              *out->add_putaway()->mutable_config() = Q(w.putaway_poses(0).m(3), 0.5);
            }
            return Status::Ok();
          });
    });
    seq_ = Start("cellplan.v1.SequencingService", [](rpc::Server& s) {
      s.AddUnary<pb::SequenceRequest, pb::SequenceResponse>(
          "cellplan.v1.SequencingService/Sequence",
          [](rpc::CallContext&, const pb::SequenceRequest& req, pb::SequenceResponse* resp) {
            for (const auto& w : req.workpieces()) {
              resp->add_order(w.id());
              resp->add_grasp_index(0);
              resp->add_putaway_index(0);
            }
            resp->mutable_stats()->set_solver("contract-fake");
            return Status::Ok();
          });
    });
    path_ = Start("cellplan.v1.PathService", [](rpc::Server& s) {
      s.AddUnary<pb::PlanSegmentRequest, pb::PlanSegmentResponse>(
          "cellplan.v1.PathService/PlanSegment",
          [](rpc::CallContext&, const pb::PlanSegmentRequest& req, pb::PlanSegmentResponse* resp) {
            resp->set_outcome(pb::SEGMENT_PLANNED);  // every answer carries its outcome
            auto* seg = resp->mutable_segment();
            seg->set_planner("direct");
            for (int i = 0; i < 2; ++i) {
              auto* p = seg->add_points();
              p->set_t(0.5 * i);
              const auto& q = i == 0 ? req.segment().start() : req.segment().goal();
              *p->mutable_q() = q.q();
              p->mutable_qd()->Resize(6, 0.0);
            }
            seg->set_duration_s(0.5);
            return Status::Ok();
          });
    });
    gateway_ = std::make_unique<testing::ServiceProcess>(testing::ServiceProcess::OnFreePort(
        std::string(CELLPLAN_BIN_DIR) + "/cellplan-gateway",
        {"--ik", ik_->bound_endpoint(), "--seq", seq_->bound_endpoint(), "--path",
         path_->bound_endpoint()}));
    ASSERT_TRUE(gateway_->started());
    endpoint_ = gateway_->endpoint();
    const Status up = gateway_->WaitHealthy("cellplan.v1.Gateway");
    ASSERT_TRUE(up.ok()) << "gateway never became healthy: " << up.ToString() << "\n"
                         << gateway_->Log();
  }

  static void TearDownTestSuite() {
    gateway_.reset();
    for (auto* s : {&ik_, &seq_, &path_})
      if (*s) {
        (*s)->Shutdown();
        s->reset();
      }
  }

  static std::unique_ptr<rpc::Server> Start(const std::string& name,
                                            const std::function<void(rpc::Server&)>& reg) {
    rpc::ServerOptions o;
    o.service_name = name;
    o.endpoint = "tcp://127.0.0.1:0";
    o.workers = 4;
    auto s = std::make_unique<rpc::Server>(o);
    reg(*s);
    s->Start();
    return s;
  }

  static pb::PlanRequest Request(int n, bool with_unreachable) {
    pb::PlanRequest r;
    r.mutable_robot()->set_preset("ur5");
    r.mutable_cell()->add_workpiece_types()->set_name("box");
    *r.mutable_task()->mutable_start() = Q(0, 0);
    *r.mutable_task()->mutable_end() = Q(0, 0);
    for (int i = 0; i < n; ++i) {
      auto* w = r.mutable_task()->add_workpieces();
      w->set_id("wp" + std::to_string(i));
      for (int k = 0; k < 2; ++k) {
        auto* p = k == 0 ? w->add_grasp_poses() : w->add_putaway_poses();
        for (int j = 0; j < 16; ++j) p->add_m(j % 5 == 0 ? 1 : 0);
        p->set_m(3, (with_unreachable && i == 1 && k == 0) ? 99.0 : 0.1 * (i + 1) * (k ? -1 : 1));
      }
    }
    return r;
  }

  static inline std::unique_ptr<rpc::Server> ik_, seq_, path_;
  static inline std::unique_ptr<testing::ServiceProcess> gateway_;
  static inline std::string endpoint_;
};

TEST_F(GatewayContract, HealthAnswersServing) {
  rpc::Client c({.endpoints = {endpoint_}});
  pb::HealthRequest req;
  pb::HealthResponse resp;
  Status s = c.Call("cellplan.v1.Gateway/Health", req, &resp, {.deadline = 2000ms});
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(resp.status(), pb::HealthResponse::SERVING);
}

TEST_F(GatewayContract, PlanStreamsOverTheWire) {
  rpc::Client c({.endpoints = {endpoint_}});
  std::vector<pb::PlanEvent> events;
  Status s = c.CallStream<pb::PlanEvent>("cellplan.v1.Gateway/Plan", Request(4, true),
                                         [&](const pb::PlanEvent& e) { events.push_back(e); },
                                         {.deadline = 10000ms});
  ASSERT_TRUE(s.ok()) << s.ToString() << "\n" << gateway_->Log();
  ASSERT_GE(events.size(), 2u);
  EXPECT_TRUE(events.front().has_accepted());
  ASSERT_TRUE(events.back().has_summary());
  const auto& sum = events.back().summary();
  EXPECT_EQ(sum.status(), pb::PLAN_PARTIAL);
  ASSERT_EQ(sum.unreachable_size(), 1);
  EXPECT_EQ(sum.unreachable(0).workpiece(), "wp1");
  uint32_t next = 0;
  for (const auto& e : events)
    if (e.has_segment()) EXPECT_EQ(e.segment().index(), next++);
  EXPECT_EQ(next, 7u);
  EXPECT_DOUBLE_EQ(sum.motion_time_s(), 3.5);
}

TEST_F(GatewayContract, BadRequestIsInvalidArgumentNamingTheField) {
  rpc::Client c({.endpoints = {endpoint_}});
  auto req = Request(2, false);
  req.mutable_task()->mutable_workpieces(1)->set_id("wp0");
  Status s = c.CallStream<pb::PlanEvent>("cellplan.v1.Gateway/Plan", req,
                                         [](const pb::PlanEvent&) {}, {.deadline = 5000ms});
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(s.field, "task.workpieces[1].id");
}

TEST_F(GatewayContract, ClientExitCodes) {
  const std::string dir = ::testing::TempDir();
  const std::string cell = std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml";
  const std::string bin = std::string(CELLPLAN_BIN_DIR) + "/cellplan";
  ASSERT_EQ(RunToExit({bin, "gen-task", "--workpieces", "3", "--seed", "4", "--format", "txt",
                       "--out", dir + "gw-task.txt"}, "/dev/null"), 0);
  // Complete plan through the gateway (the fake services accept any pose).
  const std::string out = dir + "gw-plan.json";
  int rc = RunToExit({bin, "plan", "--cell", cell, "--task", dir + "gw-task.txt", "--out", out,
                      "--urscript", dir + "gw-plan.script", "--gateway", endpoint_},
                     dir + "gw-client.log");
  ASSERT_EQ(rc, 0) << Slurp(dir + "gw-client.log");
  auto j = nlohmann::json::parse(Slurp(out));
  EXPECT_EQ(j["format"], "cellplan.plan/2");
  EXPECT_EQ(j["segments"].size(), 7u);
  EXPECT_NE(Slurp(dir + "gw-plan.script").find("def cellplan_gripper_close():"), std::string::npos);
  // A malformed task: exit 2, naming the line.
  std::ofstream(dir + "gw-bad.txt") << "0 0 0 0 0 0\n0 0 0 0 0 0\n1 0 0 x\n";
  rc = RunToExit({bin, "plan", "--cell", cell, "--task", dir + "gw-bad.txt", "--out", out,
                  "--gateway", endpoint_}, dir + "gw-client.log");
  EXPECT_EQ(rc, 2);
  EXPECT_NE(Slurp(dir + "gw-client.log").find("gw-bad.txt, line 3:"), std::string::npos)
      << Slurp(dir + "gw-client.log");
  // Nobody at the gateway endpoint: exit 4.
  rc = RunToExit({bin, "plan", "--cell", cell, "--task", dir + "gw-task.txt", "--out", out,
                  "--gateway", "tcp://127.0.0.1:1", "--deadline-ms", "1500"}, dir + "gw-client.log");
  EXPECT_EQ(rc, 4) << Slurp(dir + "gw-client.log");
}

}  // namespace
}  // namespace cellplan
