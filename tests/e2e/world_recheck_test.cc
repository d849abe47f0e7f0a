// The e2e world re-check itself (no cluster): it must see a present workpiece a plan runs into,
// and leave alone the one being grasped.
#include "tests/e2e/world_recheck.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/kinematics/inverse_kinematics.h"

namespace cellplan::e2e {
namespace {

using nlohmann::json;

const std::string kCell = std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml";

Eigen::Isometry3d Down(double x, double y, double z, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

std::vector<double> Row(const Eigen::Isometry3d& p) {
  std::vector<double> m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m.push_back(p.matrix()(r, c));
  return m;
}

class WorldRecheck : public ::testing::Test {
 protected:
  void SetUp() override {
    const config::CellFile f = config::LoadCellFile(kCell);
    model_ = collision::CollisionModelFromProto(f.robot, f.cell);
    expect_.workpiece_ids = {"wp0", "wp1"};
    expect_.grasp_poses["wp0"] = {Row(Down(0.40, -0.30, 0.04, 0))};
    expect_.grasp_poses["wp1"] = {Row(Down(0.30, -0.30, 0.04, 0))};
  }
  // The IK solution free in the static cell (empty-handed) nearest `near` (the first if empty).
  std::vector<double> Config(const Eigen::Isometry3d& tcp, const std::vector<double>& near = {}) {
    std::vector<double> best;
    double best_d = 1e18;
    for (const auto& s : kinematics::SolveIk(model_->robot(), tcp).solutions) {
      if (!model_->IsFree(s.q)) continue;
      double d = 0;
      for (size_t k = 0; k < near.size(); ++k) d = std::max(d, std::abs(s.q[k] - near[k]));
      if (d < best_d) {
        best_d = d;
        best.assign(s.q.data(), s.q.data() + 6);
      }
      if (near.empty()) break;
    }
    if (best.empty()) ADD_FAILURE() << "no free IK solution";
    return best.empty() ? std::vector<double>(6, 0.0) : best;
  }
  static json Plan(const std::vector<double>& a, const std::vector<double>& b) {
    json plan;
    plan["picks"] = json::array();
    json seg;
    seg["from"] = "start";
    seg["to"] = "grasp:wp0";
    seg["holding"] = nullptr;
    seg["planner"] = "direct";
    seg["points"] = json::array({json{{"q", a}}, json{{"q", b}}});
    plan["segments"] = json::array({seg});
    return plan;
  }
  std::unique_ptr<collision::CollisionModel> model_;
  PlanExpectations expect_;
};

TEST_F(WorldRecheck, TheGraspedPieceIsNoObstacleItsNeighbourIs) {
  // Straight down onto wp0: wp0 is the one being grasped, wp1 is 10 cm away.
  const std::vector<double> above0 = Config(Down(0.40, -0.30, 0.12, 0));
  const json clean = Plan(above0, Config(Down(0.40, -0.30, 0.04, 0), above0));
  EXPECT_TRUE(CheckPlanWorld(clean, expect_, kCell).empty());
  // Down onto wp1 turned by 90 degrees: the fingers land in it.
  const std::vector<double> above1 = Config(Down(0.30, -0.30, 0.12, M_PI / 2));
  const json bad = Plan(above1, Config(Down(0.30, -0.30, 0.04, M_PI / 2), above1));
  const auto problems = CheckPlanWorld(bad, expect_, kCell);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("workpiece:wp1"), std::string::npos) << problems[0];
}

// The planner keeps the full safety margin (5 mm) at its dense samples, so between them only half
// of it: the re-check holds every state to 2.5 mm. Down onto wp0 with wp1 beside it across the
// fingers (tool y): the fingers at the release width (0.05) reach 35 mm from the TCP, wp1's near
// edge is 15 mm from its centre, so the clearance is d - 50 mm.
TEST_F(WorldRecheck, HalfTheSafetyMarginBetweenSamples) {
  const std::vector<double> above = Config(Down(0.40, -0.30, 0.12, 0));
  const json plan = Plan(above, Config(Down(0.40, -0.30, 0.04, 0), above));
  const auto check = [&](double d) {
    PlanExpectations e = expect_;
    e.grasp_poses["wp1"] = {Row(Down(0.40, -0.30 + d, 0.04, 0))};
    return CheckPlanWorld(plan, e, kCell);
  };
  EXPECT_TRUE(check(0.054).empty());  // 4 mm: within the margin, not within half of it
  const auto problems = check(0.052);  // 2 mm
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("workpiece:wp1"), std::string::npos) << problems[0];
}

// Issue 12: the same worlds on the exact meshes, at contact. The fingers landing in wp1 are a real
// contact there too; a 2 mm clearance (inside half the margin) is none.
TEST_F(WorldRecheck, ExactMeshesSeeRealContactsOnly) {
  const std::vector<double> above1 = Config(Down(0.30, -0.30, 0.12, M_PI / 2));
  const json bad = Plan(above1, Config(Down(0.30, -0.30, 0.04, M_PI / 2), above1));
  const auto problems = CheckPlanWorld(bad, expect_, kCell, WorldRecheckModel::kExactMeshes);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("workpiece:wp1"), std::string::npos) << problems[0];

  const std::vector<double> above = Config(Down(0.40, -0.30, 0.12, 0));
  const json plan = Plan(above, Config(Down(0.40, -0.30, 0.04, 0), above));
  PlanExpectations e = expect_;
  e.grasp_poses["wp1"] = {Row(Down(0.40, -0.30 + 0.052, 0.04, 0))};
  EXPECT_FALSE(CheckPlanWorld(plan, e, kCell).empty());  // the planner's model, half the margin
  EXPECT_TRUE(CheckPlanWorld(plan, e, kCell, WorldRecheckModel::kExactMeshes).empty());
  e.grasp_poses["wp1"] = {Row(Down(0.40, -0.30 + 0.049, 0.04, 0))};  // 1 mm into a finger
  const auto touch = CheckPlanWorld(plan, e, kCell, WorldRecheckModel::kExactMeshes);
  ASSERT_EQ(touch.size(), 1u);
  EXPECT_NE(touch[0].find("workpiece:wp1"), std::string::npos) << touch[0];
}

}  // namespace
}  // namespace cellplan::e2e
