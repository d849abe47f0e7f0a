// The demo cell (deploy/demo/cell.yaml) as the planner sees it.
#include <gtest/gtest.h>

#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "tests/unit/collision/test_util.h"

namespace cellplan::collision {
namespace {

using kinematics::Joints;

class DemoCell : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const config::CellFile file =
        config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml");
    model_ = CollisionModelFromProto(file.robot, file.cell).release();
  }
  static void TearDownTestSuite() { delete model_; }

  // Collision-free IK solutions of a pose.
  // `phase`: the segment kind whose phase-limited pairs apply (the rest pose of that move).
  static std::vector<Joints> FreeSolutions(const Eigen::Isometry3d& tcp, const std::string& holding,
                                           std::string* why = nullptr, int phase = -1) {
    std::vector<Joints> out;
    const auto ik = kinematics::SolveIk(model_->robot(), tcp);
    CheckOptions o;
    o.holding = holding;
    o.allow_phases = phase < 0 ? 0u : PhaseBit(phase);
    for (const auto& s : ik.solutions) {
      const CollisionResult r = model_->Check(s.q, o);
      if (!r.in_collision) {
        out.push_back(s.q);
      } else if (why) {
        *why += r.body_a + "/" + r.body_b + " ";
      }
    }
    return out;
  }
  static CollisionModel* model_;
};
CollisionModel* DemoCell::model_ = nullptr;

const Joints kStart = (Joints() << M_PI / 2, -M_PI / 2, M_PI / 2, -M_PI / 2, -M_PI / 2, 0).finished();

TEST_F(DemoCell, StartConfigIsFreeEmptyAndHolding) {
  const CollisionResult r = model_->Check(kStart);
  EXPECT_FALSE(r.in_collision) << r.body_a << " / " << r.body_b;
  EXPECT_TRUE(model_->IsFree(kStart, "box"));
  // The TCP parks where the issue says.
  const Eigen::Vector3d tcp = kinematics::ForwardKinematics(model_->robot(), kStart).translation();
  EXPECT_NEAR(tcp.x(), 0.11, 0.01);
  EXPECT_NEAR(tcp.y(), -0.49, 0.01);
  EXPECT_NEAR(tcp.z(), 0.28, 0.01);
}

TEST_F(DemoCell, GraspsOverTheTrayAreFree) {
  for (double x = 0.25; x <= 0.551; x += 0.05) {
    for (double y = -0.40; y <= -0.199; y += 0.05) {
      for (double yaw : {0.0, M_PI / 2, M_PI / 4}) {
        std::string why;
        EXPECT_FALSE(FreeSolutions(testing::ToolDown({x, y, 0.04}, yaw), "", &why).empty())
            << "grasp at " << x << ", " << y << " yaw " << yaw << ": " << why;
        // Just after closing the gripper the piece still rests on the tray: allowed at the start
        // of the grasp retreat only (issue #15).
        EXPECT_FALSE(FreeSolutions(testing::ToolDown({x, y, 0.04}, yaw), "box", nullptr,
                                   v1::SEGMENT_KIND_GRASP_RETREAT)
                         .empty())
            << "holding at " << x << ", " << y;
        EXPECT_TRUE(FreeSolutions(testing::ToolDown({x, y, 0.04}, yaw), "box").empty());
      }
    }
  }
}

TEST_F(DemoCell, PutDownsOverEverySlotAreFree) {
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 8; ++j) {
      const double x = 0.22 + 0.06 * i, y = 0.19875 + 0.0575 * j;  // gen-task's slots
      for (double yaw : {0.0, M_PI / 2}) {
        std::string why;
        EXPECT_FALSE(FreeSolutions(testing::ToolDown({x, y, 0.06}, yaw), "box", &why,
                                   v1::SEGMENT_KIND_PUT_APPROACH)
                         .empty())
            << "put-down at slot " << x << ", " << y << " yaw " << yaw << ": " << why;
      }
    }
  }
}

TEST_F(DemoCell, ToolInThePostNamesThePost) {
  const auto ik = kinematics::SolveIk(model_->robot(), testing::ToolDown({0.45, 0.02, 0.25}));
  ASSERT_FALSE(ik.solutions.empty());
  int named_post = 0;
  for (const auto& s : ik.solutions) {
    const CollisionResult r = model_->Check(s.q);
    EXPECT_TRUE(r.in_collision);
    named_post += r.body_b == "post";
  }
  EXPECT_GT(named_post, 0);
}

// The demo cell with the real UR5 (deploy/demo/cell.yaml: URDF meshes), the exact verdict
// (its pinned spheres confirmed on the meshes).
class DemoCellUr5Urdf : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    config::CellFile file =
        config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml");
    file.robot.set_collision_check(v1::COLLISION_CHECK_EXACT);
    model_ = CollisionModelFromProto(file.robot, file.cell).release();
  }
  static void TearDownTestSuite() { delete model_; }
  static CollisionModel* model_;
};
CollisionModel* DemoCellUr5Urdf::model_ = nullptr;

// A known free and a known colliding configuration, with the bodies named by their URDF links.
TEST_F(DemoCellUr5Urdf, RealUr5KnownFreeAndCollidingConfigurations) {
  const auto names = model_->BodyNames();
  ASSERT_NE(std::find(names.begin(), names.end(), "wrist_1_link"), names.end());
  EXPECT_FALSE(model_->Check(kStart).in_collision);
  // Shoulder lifted and elbow bent down so that the forearm and wrist come down onto the table in
  // front of the robot (the TCP ends well below the table top).
  const Joints down = (Joints() << 0, -0.3, 1.9, 0, M_PI / 2, 0).finished();
  const CollisionResult r = model_->Check(down);
  ASSERT_TRUE(r.in_collision);
  EXPECT_FALSE(r.self_collision);
  EXPECT_EQ(r.body_b, "table");
  EXPECT_TRUE(r.body_a == "forearm_link" || r.body_a == "wrist_1_link" || r.body_a == "wrist_2_link" ||
              r.body_a == "wrist_3_link" || r.body_a.rfind("gripper.", 0) == 0)
      << r.body_a;
}

TEST_F(DemoCell, TableIsAnObstacleForTheArm) {
  // Tool pointing down with the TCP 2 cm under the table top.
  int hits = 0;
  for (const auto& s : kinematics::SolveIk(model_->robot(), testing::ToolDown({0.5, 0.0, -0.02})).solutions) {
    const CollisionResult r = model_->Check(s.q);
    EXPECT_TRUE(r.in_collision);
    hits += r.body_b == "table";
  }
  EXPECT_GT(hits, 0);
}

}  // namespace
}  // namespace cellplan::collision
