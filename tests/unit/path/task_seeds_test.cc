// Task-like roadmap seeds over the demo cell: only tops within TaskSeedReach are seeded (the
// looser bound along the whole chain seeded the stretched table corners and made the workflow
// bench's plans 9 % slower), deterministic per seed, and capped.
#include "services/path/lib/task_seeds.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/collision/cell_model.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "tests/unit/path/demo_util.h"

namespace cellplan::path {
namespace {

TEST(TaskSeeds, ReachIsTheUpperArmAndForearm) {
  const kinematics::RobotModel ur5 = kinematics::MakePresetRobot("ur5");
  EXPECT_NEAR(TaskSeedReach(ur5), 0.425 + 0.39225, 1e-9);
  const kinematics::RobotModel ur10 = kinematics::MakePresetRobot("ur10");
  EXPECT_NEAR(TaskSeedReach(ur10), 0.612 + 0.5723, 1e-3);
}

TEST(TaskSeeds, DemoCellSeedsStayWithinTheReach) {
  const config::CellFile file = testing::LoadDemoCell();
  const kinematics::RobotModel robot = kinematics::RobotFromProto(file.robot, "robot");
  const collision::CellModel cell = collision::CellFromProto(file.cell, "cell");
  // The demo cell's UR5: upper arm + forearm, written out (not TaskSeedReach, which a looser rule
  // would change along with the seeds).
  const double reach = 0.425 + 0.39225;
  const std::vector<Joints> seeds = TopDownSeeds(robot, cell, 1 << 20, 1);
  ASSERT_GT(seeds.size(), 1000u);
  double farthest = 0;
  for (const Joints& q : seeds) {
    const Eigen::Vector3d tcp = kinematics::ForwardKinematics(robot, q).translation();
    farthest = std::max(farthest, (tcp - robot.base.translation()).head<2>().norm());
  }
  // The TCP is straight above its top. The chain's triangle bound (1.25 m) let in the demo
  // table's tops at 0.874 m (the arm reaches them top-down, stretched): this fails on them.
  EXPECT_LE(farthest, reach + 1e-6);
  EXPECT_GT(farthest, 0.5);  // not only the tops next to the base
}

TEST(TaskSeeds, DeterministicAndCapped) {
  const config::CellFile file = testing::LoadDemoCell();
  const kinematics::RobotModel robot = kinematics::RobotFromProto(file.robot, "robot");
  const collision::CellModel cell = collision::CellFromProto(file.cell, "cell");
  const std::vector<Joints> a = TopDownSeeds(robot, cell, 600, 7);
  const std::vector<Joints> b = TopDownSeeds(robot, cell, 600, 7);
  ASSERT_EQ(a.size(), 600u);
  ASSERT_EQ(b.size(), a.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]);
  EXPECT_NE(TopDownSeeds(robot, cell, 600, 8)[0], a[0]);
}

}  // namespace
}  // namespace cellplan::path
