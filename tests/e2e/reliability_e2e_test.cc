// Reliability under faults and load: replicas killed mid-plan, services restarted, concurrent plans.
#include <signal.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <future>
#include <nlohmann/json.hpp>
#include <thread>

#include "cellplan/v1/health.pb.h"
#include "common/rpc/client.h"
#include "tests/e2e/cluster.h"
#include "tests/e2e/plan_checks.h"

namespace cellplan::e2e {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

std::string GenTask(const Cluster& c, int n, int seed, const std::string& dir) {
  const RunResult r = c.Client({"gen-task", "--workpieces", std::to_string(n), "--seed",
                                std::to_string(seed), "--format", "txt"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::string path = dir + "/task-" + std::to_string(seed) + ".txt";
  WriteFile(path, r.out);
  return path;
}

std::vector<std::string> PlanArgs(const std::string& task, const std::string& out, int deadline_ms) {
  return {"plan", "--cell", SourceDir() + "/deploy/demo/cell.yaml", "--task", task, "--out", out,
          "--deadline-ms", std::to_string(deadline_ms)};
}

// Polls a service's Health until it reports at least one call in flight (Health itself is served
// on the I/O thread and is not counted); false when none is seen before `timeout`.
bool WaitForWorkInFlight(const std::string& endpoint, std::chrono::milliseconds timeout) {
  rpc::Client client({.endpoints = {endpoint}});
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    v1::HealthResponse health;
    const Status s = client.Call("cellplan.v1.PathService/Health", v1::HealthRequest(), &health,
                                 {.deadline = 1000ms, .idempotent = true});
    if (s.ok() && health.in_flight() > 0) return true;
    std::this_thread::sleep_for(5ms);
  }
  return false;
}

void ExpectValidPlan(const std::string& task_path, const std::string& plan_path) {
  const std::string text = ReadFile(plan_path);
  ASSERT_FALSE(text.empty()) << "no plan written to " << plan_path;
  PlanExpectations e = ExpectationsFromTextTask(ReadFile(task_path));
  // The real UR5's FK along its URDF chain, and every segment against the world of its moment: a
  // plan finished by the surviving replicas must be as collision-free as any other.
  e.cell_file = SourceDir() + "/deploy/demo/cell.yaml";
  for (const auto& p : CheckPlan(json::parse(text), e)) ADD_FAILURE() << plan_path << ": " << p;
}

TEST(Reliability, PathReplicaKilledMidPlanTheOthersFinishIt) {
  Cluster cluster("path=3");
  ASSERT_TRUE(cluster.started()) << cluster.launch_log();
  const std::string dir = MakeTempDir("cellplan-rel");
  const std::string task = GenTask(cluster, 40, 21, dir), out = dir + "/plan.json";
  Background plan({BinDir() + "/cellplan", "plan", "--cell",
                   SourceDir() + "/deploy/demo/cell.yaml", "--task", task, "--out", out,
                   "--gateway", cluster.gateway(), "--deadline-ms", "60000"},
                  {});
  const int victim = cluster.pid("path-1");
  ASSERT_GT(victim, 0);
  // Kill it only while it holds work of this plan, so the others must take that work over.
  ASSERT_TRUE(WaitForWorkInFlight(cluster.endpoint("path-1"), 30s))
      << "path-1 never had a call in flight during the plan";
  kill(victim, SIGKILL);
  const int rc = plan.Wait(90s);
  EXPECT_EQ(rc, 0) << plan.ReadStdout();
  ExpectValidPlan(task, out);
}

TEST(Reliability, NoPathReplicaLeftFailsUnavailableWithinTheDeadline) {
  Cluster cluster("path=2");
  ASSERT_TRUE(cluster.started()) << cluster.launch_log();
  const std::string dir = MakeTempDir("cellplan-rel");
  const std::string task = GenTask(cluster, 5, 22, dir);
  kill(cluster.pid("path-0"), SIGKILL);
  kill(cluster.pid("path-1"), SIGKILL);
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = cluster.Client(PlanArgs(task, dir + "/plan.json", 10000), 30s);
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 4) << r.out << r.err;
  EXPECT_LT(elapsed, 15s) << "the deadline was 10 s";
  EXPECT_TRUE(r.err.find("UNAVAILABLE") != std::string::npos ||
              r.err.find("DEADLINE_EXCEEDED") != std::string::npos)
      << r.err;
}

TEST(Reliability, RestartedServiceIsReconnected) {
  Cluster cluster;
  ASSERT_TRUE(cluster.started()) << cluster.launch_log();
  const std::string dir = MakeTempDir("cellplan-rel");
  const std::string task = GenTask(cluster, 5, 23, dir);
  ASSERT_EQ(cluster.Client(PlanArgs(task, dir + "/a.json", 30000)).exit_code, 0);
  for (const std::string name : {"seq", "ik-0", "path-0"}) {
    kill(cluster.pid(name), SIGKILL);
    ASSERT_TRUE(cluster.Restart(name)) << name;
  }
  const RunResult r = cluster.Client(PlanArgs(task, dir + "/b.json", 30000));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  ExpectValidPlan(task, dir + "/b.json");
}

TEST(Reliability, TwentyConcurrentPlansAllCompleteAndAreValid) {
  Cluster cluster;
  ASSERT_TRUE(cluster.started()) << cluster.launch_log();
  const std::string dir = MakeTempDir("cellplan-rel");
  std::vector<std::string> tasks;
  for (int i = 0; i < 20; ++i) tasks.push_back(GenTask(cluster, 10, 100 + i, dir));
  std::vector<std::future<RunResult>> runs;
  for (int i = 0; i < 20; ++i) {
    runs.push_back(std::async(std::launch::async, [&, i] {
      return cluster.Client(PlanArgs(tasks[i], dir + "/plan-" + std::to_string(i) + ".json", 120000),
                            150s);
    }));
  }
  for (int i = 0; i < 20; ++i) {
    const RunResult r = runs[i].get();
    EXPECT_EQ(r.exit_code, 0) << "plan " << i << ": " << r.err;
    ExpectValidPlan(tasks[i], dir + "/plan-" + std::to_string(i) + ".json");
  }
}

}  // namespace
}  // namespace cellplan::e2e
