// Issue 12: a second robot from the same source (the real UR10 of ros-industrial/universal_robot:
// URDF, collision meshes, pinned spheres and self-collision pairs) planned end to end through the
// real cluster, so that nothing is UR5-specific. Each plan is checked against models independent
// of the planner's: FK of the UR10's chain for the task poses, the UR10's exact link meshes against
// the static cell, the pieces present at each moment and the held piece (no spheres, no margin),
// and the planner's own world at half the margin. The cell (tests/data/cells/ur10_cell.yaml) puts
// the far tray pieces beyond the UR5's reach: they must be picked, with the UR10's joints.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "common/config/cell_file.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/kinematics/robot_model.h"
#include "common/kinematics/robot_proto.h"
#include "tests/e2e/mesh_recheck.h"
#include "tests/e2e/plan_checks.h"
#include "tests/e2e/ur10_cluster.h"
#include "tests/e2e/world_recheck.h"

namespace cellplan::e2e {
namespace {

using nlohmann::json;

Eigen::Isometry3d Pose16(const std::vector<double>& m) {
  Eigen::Matrix4d t;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) t(r, c) = m.at(4 * r + c);
  return Eigen::Isometry3d(t);
}

class Ur10E2E : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(cluster_.started()) << cluster_.launch_log();
    dir_ = MakeTempDir("cellplan-ur10");
  }

  // A demo task (gen-task: poses in the cell frame, which the UR10 cell shares with the demo's).
  std::string GenTask(int n, int seed) {
    const RunResult r = cluster_.Client({"gen-task", "--workpieces", std::to_string(n), "--seed",
                                         std::to_string(seed), "--format", "yaml"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out;
  }

  RunResult Plan(const std::string& task_text, json* plan) {
    const std::string task = dir_ + "/task.yaml", out = dir_ + "/plan.json";
    WriteFile(task, task_text);
    const RunResult r = cluster_.Client({"plan", "--cell", Ur10Cell(), "--task", task, "--out", out,
                                         "--deadline-ms", "60000"},
                                        std::chrono::seconds(90));
    const std::string text = ReadFile(out);
    if (!text.empty()) *plan = json::parse(text);
    return r;
  }

  // FK on the UR10's chain; every segment's world (planner's model).
  static PlanExpectations Expect(const std::string& text) { return ExpectationsFromYamlTask(text, Ur10Cell()); }

  // Every check of a UR10 plan.
  void CheckUr10Plan(const json& plan, const PlanExpectations& expect) {
    for (const auto& p : CheckPlan(plan, expect)) ADD_FAILURE() << p;
    // The independent model: the exact meshes, at contact. The static cell and the held piece
    // along every 0.005 rad, then the full world of each moment (present pieces) along 0.5 deg.
    MeshRecheckStats stats;
    for (const auto& p : MeshRecheck(plan, Ur10Cell(), {}, &stats)) ADD_FAILURE() << p;
    EXPECT_EQ(stats.segments, static_cast<int>(plan["segments"].size()));
    for (const auto& p : CheckPlanWorld(plan, expect, Ur10Cell(), WorldRecheckModel::kExactMeshes))
      ADD_FAILURE() << p;

    // The plan's joints are the UR10's: its names, speeds and limits (the URDF's), not the UR5's.
    const kinematics::RobotModel ur10 = kinematics::RobotFromProto(config::LoadCellFile(Ur10Cell()).robot);
    const kinematics::RobotModel ur5 =
        kinematics::RobotFromProto(config::LoadCellFile(SourceDir() + "/deploy/demo/cell.yaml").robot);
    const std::vector<double> v_max = plan["robot"]["v_max"].get<std::vector<double>>();
    ASSERT_EQ(v_max.size(), 6u);
    for (int j = 0; j < 6; ++j) EXPECT_DOUBLE_EQ(v_max[j], ur10.v_max[j]) << "joint " << j;
    EXPECT_NEAR(v_max[0], 2 * M_PI / 3, 1e-9);  // the UR10's base: 120 deg/s (the UR5's 180)
    EXPECT_NE(v_max[0], ur5.v_max[0]);
    EXPECT_EQ(plan["robot"]["joint_names"].get<std::vector<std::string>>()[0], "shoulder_pan_joint");
    for (const auto& seg : plan["segments"]) {
      for (const auto& pt : seg["points"]) {
        const std::vector<double> q = pt["q"].get<std::vector<double>>();
        for (int j = 0; j < 6; ++j) {
          EXPECT_GE(q[j], ur10.lower[j] - 1e-9) << "joint " << j;
          EXPECT_LE(q[j], ur10.upper[j] + 1e-9) << "joint " << j;
        }
      }
    }
  }

  // The picks whose grasp the UR5 (its own URDF, at the UR10's base) has no IK solution for at
  // all; each is within the UR10's reach and more than 0.85 m from its base axis.
  static int PicksBeyondTheUr5(const json& plan) {
    kinematics::RobotModel ur5 =
        kinematics::RobotFromProto(config::LoadCellFile(SourceDir() + "/deploy/demo/cell.yaml").robot);
    const kinematics::RobotModel ur10 = kinematics::RobotFromProto(config::LoadCellFile(Ur10Cell()).robot);
    ur5.base = ur10.base;
    ur5.tcp_offset_z = ur10.tcp_offset_z;
    const Eigen::Vector3d base = ur10.base.translation();
    int beyond = 0;
    for (const auto& pick : plan["picks"]) {
      const Eigen::Isometry3d grasp = Pose16(pick["grasp_pose"].get<std::vector<double>>());
      const double radius = (grasp.translation() - base).head<2>().norm();
      EXPECT_LT(radius, 1.3);  // the UR10's reach
      EXPECT_FALSE(kinematics::SolveIk(ur10, grasp).solutions.empty()) << pick["workpiece"];
      if (!kinematics::SolveIk(ur5, grasp).solutions.empty()) continue;
      ++beyond;  // the UR5 has no solution at all for this grasp: past its reach
      EXPECT_GT(radius, 0.85) << pick["workpiece"];
    }
    return beyond;
  }

  Cluster cluster_{"", Ur10ClusterEnv()};
  std::string dir_;
};

// Ten pieces, all picked; among them pieces beyond the UR5's reach: the UR5 (its own URDF, at the
// UR10's base) has no IK solution at all for their grasp (0.85 m and more from the base axis;
// the UR5 still reaches a grasp 0.852 m out), the UR10's plan picks them.
TEST_F(Ur10E2E, TenPiecesOnTheRealUr10IncludingThoseBeyondTheUr5sReach) {
  ASSERT_TRUE(cluster_.WaitRoadmapsBuilt(std::chrono::minutes(5), Ur10Cell()));
  const std::string task = GenTask(10, 12);
  json plan;
  const RunResult r = Plan(task, &plan);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(plan["status"], "OK");
  ASSERT_EQ(plan["order"].size(), 10u);
  const PlanExpectations expect = Expect(task);
  CheckUr10Plan(plan, expect);

  const int beyond = PicksBeyondTheUr5(plan);
  std::printf("UR10: %d of 10 pieces picked where the UR5 has no IK solution\n", beyond);
  EXPECT_GE(beyond, 2);
}

// Forty pieces (the fixture's every slot): a full tray on the UR10, every check as above.
TEST_F(Ur10E2E, FortyPiecesOnTheRealUr10) {
  ASSERT_TRUE(cluster_.WaitRoadmapsBuilt(std::chrono::minutes(5), Ur10Cell()));
  const std::string task = GenTask(40, 13);
  json plan;
  const RunResult r = Plan(task, &plan);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(plan["status"], "OK");
  EXPECT_EQ(plan["order"].size(), 40u);
  CheckUr10Plan(plan, Expect(task));
  const int beyond = PicksBeyondTheUr5(plan);
  std::printf("UR10: %d of 40 pieces picked where the UR5 has no IK solution\n", beyond);
  EXPECT_GE(beyond, 5);
}

}  // namespace
}  // namespace cellplan::e2e
