// Cancellation through the whole cluster: a plan whose client cancels, disappears, or runs out of
// time is stopped in the gateway, and its calls in flight with it; everything stays healthy.
#include <signal.h>

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "cellplan/v1/gateway.pb.h"
#include "cellplan/v1/health.pb.h"
#include "common/config/cell_file.h"
#include "common/rpc/client.h"
#include "gateway/client/gen_task.h"
#include "tests/e2e/cluster.h"

namespace cellplan::e2e {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

v1::PlanRequest PlanOf(int workpieces, uint64_t seed) {
  const config::CellFile cell = config::LoadCellFile(SourceDir() + "/deploy/demo/cell.yaml");
  v1::PlanRequest r;
  *r.mutable_robot() = cell.robot;
  *r.mutable_cell() = cell.cell;
  *r.mutable_task() = client::GenerateDemoTask({workpieces, seed});
  r.mutable_options()->set_seed(seed);
  return r;
}

uint32_t InFlight(const std::string& endpoint, const std::string& service) {
  rpc::ClientOptions o;
  o.endpoints = {endpoint};
  rpc::Client c(o);
  v1::HealthResponse h;
  const Status s = c.Call(service + "/Health", v1::HealthRequest(), &h, {1000ms, true});
  return s.ok() ? h.in_flight() : 9999;
}

bool WaitIdle(const std::string& endpoint, const std::string& service, std::chrono::milliseconds t) {
  const auto give_up = Clock::now() + t;
  while (Clock::now() < give_up) {
    if (InFlight(endpoint, service) == 0) return true;
    std::this_thread::sleep_for(10ms);
  }
  return false;
}

// Lines of a process's log that report `method` ending with CANCELLED.
int CancelledLines(const Cluster& c, const std::string& name, const std::string& method) {
  const std::string log = ReadFile(c.run_dir() + "/" + name + ".log");
  int n = 0;
  for (size_t at = log.find(method); at != std::string::npos; at = log.find(method, at + 1)) {
    const size_t eol = log.find('\n', at);
    n += log.compare(at + method.size(), 15, " code=CANCELLED") == 0 && eol != std::string::npos;
  }
  return n;
}

// A good plan afterwards: the cluster is healthy.
void ExpectAGoodPlan(rpc::Client& gateway) {
  bool summary = false;
  const Status s = gateway.CallStream<v1::PlanEvent>(
      "cellplan.v1.Gateway/Plan", PlanOf(5, 3),
      [&](const v1::PlanEvent& e) { summary |= e.has_summary(); }, {60000ms, false});
  EXPECT_TRUE(s.ok()) << s.ToString();
  EXPECT_TRUE(summary);
}

class Cancellation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cluster_ = new Cluster("path=2");
    ASSERT_TRUE(cluster_->started()) << cluster_->launch_log();
    ASSERT_TRUE(cluster_->WaitRoadmapsBuilt());
  }
  static void TearDownTestSuite() {
    delete cluster_;
    cluster_ = nullptr;
  }
  void SetUp() override {
    ASSERT_NE(cluster_, nullptr);
    rpc::ClientOptions o;
    o.endpoints = {cluster_->gateway()};
    gateway_ = std::make_unique<rpc::Client>(o);
  }
  void ExpectAllIdle() {
    EXPECT_TRUE(WaitIdle(cluster_->gateway(), "cellplan.v1.Gateway", 5000ms));
    for (const char* p : {"path-0", "path-1"})
      EXPECT_TRUE(WaitIdle(cluster_->endpoint(p), "cellplan.v1.PathService", 5000ms)) << p;
    EXPECT_TRUE(WaitIdle(cluster_->endpoint("ik-0"), "cellplan.v1.IkService", 5000ms));
  }
  static inline Cluster* cluster_ = nullptr;
  std::unique_ptr<rpc::Client> gateway_;
};

TEST_F(Cancellation, AnExplicitCancelStopsThePlanInTheGateway) {
  const int before = CancelledLines(*cluster_, "gateway", "cellplan.v1.Gateway/Plan");
  std::atomic<bool> cancel{false};
  int segments = 0;
  const Status s = gateway_->CallStream<v1::PlanEvent>(
      "cellplan.v1.Gateway/Plan", PlanOf(40, 11),
      [&](const v1::PlanEvent& e) {
        if (e.has_segment() && ++segments == 1) cancel = true;  // seen the first move: give up
      },
      {60000ms, false, &cancel});
  EXPECT_EQ(s.code, StatusCode::kCancelled) << s.ToString();
  ExpectAllIdle();
  // The gateway's plan ended with CANCELLED (not OK at its end): the cancel reached it.
  EXPECT_EQ(CancelledLines(*cluster_, "gateway", "cellplan.v1.Gateway/Plan"), before + 1)
      << ReadFile(cluster_->run_dir() + "/gateway.log");
  ExpectAGoodPlan(*gateway_);
}

TEST_F(Cancellation, AClientThatDisappearsMidPlanIsNoticed) {
  const int before = CancelledLines(*cluster_, "gateway", "cellplan.v1.Gateway/Plan");
  const std::string dir = MakeTempDir("cellplan-cancel");
  const RunResult task = cluster_->Client({"gen-task", "--workpieces", "40", "--seed", "12",
                                           "--format", "txt"});
  ASSERT_EQ(task.exit_code, 0) << task.err;
  WriteFile(dir + "/task.txt", task.out);
  Background plan({BinDir() + "/cellplan", "plan", "--cell", SourceDir() + "/deploy/demo/cell.yaml",
                   "--task", dir + "/task.txt", "--out", dir + "/plan.json", "--gateway",
                   cluster_->gateway(), "--deadline-ms", "60000"},
                  {});
  const auto give_up = Clock::now() + 20s;
  while (InFlight(cluster_->gateway(), "cellplan.v1.Gateway") == 0 && Clock::now() < give_up)
    std::this_thread::sleep_for(5ms);
  ASSERT_EQ(InFlight(cluster_->gateway(), "cellplan.v1.Gateway"), 1u);
  std::this_thread::sleep_for(100ms);
  kill(plan.pid(), SIGKILL);
  plan.Wait(5s);
  ExpectAllIdle();
  EXPECT_EQ(CancelledLines(*cluster_, "gateway", "cellplan.v1.Gateway/Plan"), before + 1)
      << "the plan ran to its end for nobody\n" << ReadFile(cluster_->run_dir() + "/gateway.log");
  ExpectAGoodPlan(*gateway_);
}

TEST_F(Cancellation, APassedDeadlineEndsThePlanAndItsCalls) {
  const Status s = gateway_->CallStream<v1::PlanEvent>(
      "cellplan.v1.Gateway/Plan", PlanOf(40, 13), [](const v1::PlanEvent&) {}, {150ms, false});
  EXPECT_EQ(s.code, StatusCode::kDeadlineExceeded) << s.ToString();
  ExpectAllIdle();
  ExpectAGoodPlan(*gateway_);
}

}  // namespace
}  // namespace cellplan::e2e
