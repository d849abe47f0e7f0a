// Issue #15, grasps blocked by tray neighbours, through the real launcher, services and client:
// a workpiece whose every grasp is blocked by a neighbour (its open fingers would hit it) is
// picked after that neighbour; two pieces that block each other are reported by name (PARTIAL).
// Every segment is re-checked in its world (static cell + present pieces + held piece).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/e2e/cluster.h"
#include "tests/e2e/plan_checks.h"

namespace cellplan::e2e {
namespace {

using nlohmann::json;

// A task in the thesis text format (ids wp0, wp1, ...): start, end, then per workpiece its grasp
// pose (TCP at the piece centre, tool down, turned by yaw) and its fixture slot.
struct Piece {
  double x, y, yaw;
};

std::string Pose(double x, double y, double z, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  // Rz(yaw) * Rx(pi): tool z down.
  const double m[16] = {c, s, 0, x, s, -c, 0, y, 0, 0, -1, z, 0, 0, 0, 1};
  std::string out;
  for (int k = 0; k < 16; ++k) out += (k ? "\t" : "") + std::to_string(m[k]);
  return out + "\n";
}

std::string TextTask(const std::vector<Piece>& pieces) {
  const std::string home = "1.5707963267948966\t-1.5707963267948966\t1.5707963267948966\t"
                           "-1.5707963267948966\t-1.5707963267948966\t0\n";
  std::string out = home + home;
  for (size_t i = 0; i < pieces.size(); ++i) {
    out += Pose(pieces[i].x, pieces[i].y, 0.04, pieces[i].yaw);
    out += Pose(0.22 + 0.06 * static_cast<double>(i), 0.19875, 0.06, 0);  // the demo fixture's first row
  }
  return out;
}

class BlockedGraspE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(cluster_.started()) << cluster_.launch_log();
    dir_ = MakeTempDir("cellplan-blocked");
  }

  // The path service of this base refuses present workpieces (branch d15 lifts that): then the
  // world these tests are about does not exist yet, and they say so instead of failing on it.
  static bool PathRefusesPresent(const RunResult& r) {
    return r.err.find("present workpieces as obstacles are not supported") != std::string::npos;
  }

  RunResult PlanTask(const std::string& text, json* plan) {
    const std::string task = dir_ + "/task.txt", out = dir_ + "/plan.json";
    WriteFile(task, text);
    const RunResult r = cluster_.Client({"plan", "--cell", SourceDir() + "/deploy/demo/cell.yaml",
                                         "--task", task, "--out", out, "--deadline-ms", "60000"},
                                        std::chrono::seconds(90));
    const std::string body = ReadFile(out);
    if (!body.empty()) *plan = json::parse(body);
    return r;
  }

  void Check(const json& plan, const std::string& text) {
    PlanExpectations e = ExpectationsFromTextTask(text);
    e.cell_file = SourceDir() + "/deploy/demo/cell.yaml";
    for (const auto& p : CheckPlan(plan, e)) ADD_FAILURE() << p;
  }

  Cluster cluster_;
  std::string dir_;
};

// wp0 (yaw -0.6) has wp1 4.8 cm away along its grip axis (tool y = (sin yaw, -cos yaw)): wp1 is in
// the way of wp0's fingers, whose outer faces at the release width (0.05) are 3.5 cm out; the
// boxes keep 8 mm apart, above the 5 mm safety margin. wp1 is turned 90 deg more, so its own fingers close across that
// line and clear wp0. wp2 is far from both.
constexpr double kYaw = -0.6;
Piece Along(double d, double yaw) {
  return {0.40 - d * std::sin(kYaw), -0.30 + d * std::cos(kYaw), yaw};
}

TEST_F(BlockedGraspE2E, AGraspBlockedByANeighbourIsPickedAfterIt) {
  const std::string text = TextTask({Along(0, kYaw), Along(0.048, kYaw + M_PI / 2), {0.28, -0.40, kYaw}});
  json plan;
  const RunResult r = PlanTask(text, &plan);
  if (PathRefusesPresent(r)) GTEST_SKIP() << "the path service refuses present workpieces";
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(plan["status"], "OK");
  const auto order = plan["order"].get<std::vector<std::string>>();
  ASSERT_EQ(order.size(), 3u);
  const auto pos = [&](const std::string& id) { return std::find(order.begin(), order.end(), id) - order.begin(); };
  EXPECT_LT(pos("wp1"), pos("wp0"));
  Check(plan, text);
}

// wp0 and wp1 lie side by side along both grip axes (same yaw): each one's fingers hit the other, on every
// grasp, so neither can be picked first. The plan picks wp2 and names the blockers.
TEST_F(BlockedGraspE2E, TwoPiecesBlockingEachOtherArePartialNamingTheBlocker) {
  const std::string text = TextTask({Along(0, kYaw), Along(0.048, kYaw), {0.28, -0.40, kYaw}});
  json plan;
  const RunResult r = PlanTask(text, &plan);
  if (PathRefusesPresent(r)) GTEST_SKIP() << "the path service refuses present workpieces";
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  ASSERT_FALSE(plan.is_null()) << r.err;
  EXPECT_EQ(plan["status"], "PARTIAL");
  EXPECT_EQ(plan["order"].get<std::vector<std::string>>(), std::vector<std::string>{"wp2"});
  ASSERT_EQ(plan["unreachable"].size(), 2u);
  for (const auto& u : plan["unreachable"]) {
    const std::string id = u["workpiece"], reason = u["reason"];
    const std::string other = id == "wp0" ? "wp1" : "wp0";
    EXPECT_NE(reason.find(other + " (blocked in turn"), std::string::npos) << id << ": " << reason;
  }
  Check(plan, text);
}

}  // namespace
}  // namespace cellplan::e2e
