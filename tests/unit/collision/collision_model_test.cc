#include "common/collision/collision_model.h"

#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/status/status.h"
#include "tests/unit/collision/test_util.h"

namespace cellplan::collision {
namespace {

using kinematics::Joints;

// Arm straight up, shoulder pointing away (-x): near the ground on +x only the base is present.
const Joints kUp = (Joints() << -M_PI / 2, -M_PI / 2, 0, -M_PI / 2, 0, 0).finished();

kinematics::RobotModel Ur5() { return kinematics::MakePresetRobot("ur5"); }
// With the TCP at the demo gripper's tip.
kinematics::RobotModel Ur5Tool() {
  kinematics::RobotModel robot = Ur5();
  robot.tcp_offset_z = 0.15;
  return robot;
}

Obstacle Block(const std::string& name, const Eigen::Vector3d& size, const Eigen::Vector3d& centre) {
  Obstacle o;
  o.name = name;
  o.shape.kind = Shape::Kind::kBox;
  o.shape.box_size = size;
  o.pose.translation() = centre;
  return o;
}

// A low block whose -x face is `gap` from the base cylinder's side.
CellModel BlockBesideBase(double gap, double margin) {
  const double r0 = Ur5().link_radius[0];
  CellModel cell;
  cell.safety_margin = margin;
  cell.obstacles.push_back(Block("block", {0.1, 0.1, 0.02}, {r0 + gap + 0.05, 0, 0.02}));
  return cell;
}

Gripper DemoGripper() {
  Gripper g;
  g.length = 0.15;
  g.open_width = 0.08;
  g.closed_width = 0.03;
  return g;
}

WorkpieceType BoxType() {
  WorkpieceType t;
  t.name = "box";
  t.shape.kind = Shape::Kind::kBox;
  t.shape.box_size = {0.05, 0.03, 0.02};
  return t;
}

TEST(CollisionModel, TouchingCollides) {
  const CollisionModel model(Ur5(), BlockBesideBase(0.0, 0.005));
  const CollisionResult r = model.Check(kUp);
  EXPECT_TRUE(r.in_collision);
  EXPECT_FALSE(r.self_collision);
  EXPECT_EQ(r.body_a, "base");
  EXPECT_EQ(r.body_b, "block");
}

TEST(CollisionModel, PenetratingCollides) {
  EXPECT_TRUE(CollisionModel(Ur5(), BlockBesideBase(-0.02, 0.005)).Check(kUp).in_collision);
}

TEST(CollisionModel, ApartByMoreThanMarginIsFree) {
  const CollisionModel model(Ur5(), BlockBesideBase(0.006, 0.005));
  const CollisionResult r = model.Check(kUp);
  EXPECT_FALSE(r.in_collision) << r.body_a << " / " << r.body_b;
}

TEST(CollisionModel, ApartByLessThanMarginCollides) {
  const CollisionResult r = CollisionModel(Ur5(), BlockBesideBase(0.004, 0.005)).Check(kUp);
  EXPECT_TRUE(r.in_collision);
  EXPECT_EQ(r.body_b, "block");
  // Without a margin the same gap is free.
  EXPECT_FALSE(CollisionModel(Ur5(), BlockBesideBase(0.004, 0.0)).Check(kUp).in_collision);
}

TEST(CollisionModel, SphereMarginIsExact) {
  // Sphere beside the base cylinder: distance = gap exactly (both inflated by half the margin).
  for (const auto& [gap, hit] : {std::pair{0.0049, true}, std::pair{0.0051, false}}) {
    CellModel cell;
    Obstacle o;
    o.name = "ball";
    o.shape.kind = Shape::Kind::kSphere;
    o.shape.radius = 0.02;
    o.pose.translation() = Eigen::Vector3d(Ur5().link_radius[0] + gap + 0.02, 0, 0.03);
    cell.obstacles.push_back(o);
    EXPECT_EQ(CollisionModel(Ur5(), cell).Check(kUp).in_collision, hit) << gap;
  }
}

TEST(CollisionModel, MeshObstacleUsesMargin) {
  // A tetrahedron mesh whose face x = gap from the base side, at base height.
  for (const auto& [gap, hit] : {std::pair{0.004, true}, std::pair{0.006, false}, std::pair{-0.01, true}}) {
    CellModel cell;
    Obstacle o;
    o.name = "scan";
    o.shape.kind = Shape::Kind::kMesh;
    o.shape.mesh = testing::Tetrahedron(0.05, 0.05);
    o.pose.translation() = Eigen::Vector3d(Ur5().link_radius[0] + gap, -0.02, 0.01);
    cell.obstacles.push_back(o);
    EXPECT_EQ(CollisionModel(Ur5(), cell).Check(kUp).in_collision, hit) << gap;
  }
}

TEST(CollisionModel, FoldedArmSelfCollides) {
  const CollisionModel model(Ur5(), CellModel{});
  // Elbow folded back so far that the wrist comes down onto the shoulder and base.
  Joints q = (Joints() << 0, -M_PI / 2, 0, -M_PI / 2, 0, 0).finished();
  EXPECT_FALSE(model.Check(q).in_collision);
  bool found = false;
  for (double q3 = 2.6; q3 <= 3.14 && !found; q3 += 0.02) {
    q[2] = q3;
    const CollisionResult r = model.Check(q);
    if (r.in_collision) {
      found = true;
      EXPECT_TRUE(r.self_collision);
      EXPECT_NE(r.body_a, r.body_b);
      EXPECT_NE(r.body_a.find_first_not_of(' '), std::string::npos);
    }
  }
  EXPECT_TRUE(found) << "no self-collision with the elbow folded";
}

TEST(CollisionModel, GripperHitsOwnBase) {
  CellModel cell;
  cell.gripper = DemoGripper();
  const CollisionModel model(Ur5Tool(), cell);
  // The tool pointing down right beside the base: the fingers reach the base.
  const auto ik = kinematics::SolveIk(model.robot(), testing::ToolDown({0.12, 0.12, 0.05}));
  ASSERT_FALSE(ik.solutions.empty());
  int self = 0;
  for (const auto& s : ik.solutions) {
    const CollisionResult r = model.Check(s.q);
    self += r.self_collision;
  }
  EXPECT_GT(self, 0);
}

TEST(CollisionModel, AdjacentLinksAreNotChecked) {
  const CollisionModel model(Ur5(), CellModel{});
  for (const auto& [a, b] : model.CheckedSelfPairs()) {
    EXPECT_FALSE(a == "base" && b == "shoulder");
    EXPECT_FALSE(a == "wrist2" && b == "wrist3");
  }
  // The wrist against the base is a real pair.
  bool wrist_base = false;
  for (const auto& [a, b] : model.CheckedSelfPairs()) {
    wrist_base |= (a == "base" && b == "wrist1") || (a == "base" && b == "wrist3");
  }
  EXPECT_TRUE(wrist_base);
}

class HeldPieceTest : public ::testing::Test {
 protected:
  // A block whose top is 0.012 below the TCP: fingertips clear (> margin), held piece (its bottom
  // 0.01 below the TCP) within the margin.
  CellModel Cell(bool allow) const {
    CellModel cell;
    cell.gripper = DemoGripper();
    cell.workpiece_types.push_back(BoxType());
    cell.obstacles.push_back(Block("bench", {0.3, 0.3, 0.1}, {0.4, -0.3, 0.1 - 0.05}));
    if (allow) cell.allowed_collisions.emplace_back("held", "bench");
    return cell;
  }
  std::vector<Joints> Configs(const CollisionModel& model) const {
    std::vector<Joints> out;
    for (const auto& s : kinematics::SolveIk(model.robot(), testing::ToolDown({0.4, -0.3, 0.112})).solutions) {
      out.push_back(s.q);
    }
    return out;
  }
};

TEST_F(HeldPieceTest, HoldingChangesTheAnswer) {
  const CollisionModel model(Ur5Tool(), Cell(false));
  int free_empty = 0;
  for (const Joints& q : Configs(model)) {
    const CollisionResult empty = model.Check(q);
    if (empty.in_collision) continue;  // e.g. a branch with the elbow in the bench
    ++free_empty;
    const CollisionResult held = model.Check(q, "box");
    EXPECT_TRUE(held.in_collision);
    EXPECT_EQ(held.body_a, "held:box");
    EXPECT_EQ(held.body_b, "bench");
  }
  EXPECT_GT(free_empty, 0);
}

TEST_F(HeldPieceTest, AllowedPairIsIgnored) {
  const CollisionModel model(Ur5Tool(), Cell(true));
  int free_held = 0;
  for (const Joints& q : Configs(model)) free_held += model.IsFree(q, "box");
  EXPECT_GT(free_held, 0);
}

TEST(CollisionModel, UnknownHoldingAndAllowedNamesAreErrors) {
  CellModel cell;
  cell.gripper = DemoGripper();
  cell.workpiece_types.push_back(BoxType());
  const CollisionModel model(Ur5(), cell);
  try {
    model.Check(kUp, "cylinder");
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "holding");
  }
  cell.allowed_collisions.emplace_back("base", "tabel");
  try {
    CollisionModel bad(Ur5(), cell);
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "cell.allowed_collisions[0].b");
    EXPECT_NE(e.status().message.find("tabel"), std::string::npos);
  }
}

TEST(CollisionModel, LinkMeshReplacesPrimitive) {
  // A big mesh on the base (a tetrahedron reaching 0.3 m along +x) hits a block the cylinder misses.
  CellModel cell;
  cell.obstacles.push_back(Block("block", {0.05, 0.05, 0.05}, {0.25, 0.01, 0.025}));
  EXPECT_FALSE(CollisionModel(Ur5(), cell).Check(kUp).in_collision);
  LinkMesh lm;
  lm.link = 0;
  lm.mesh = testing::Tetrahedron(0.3, 0.1);
  const CollisionResult r = CollisionModel(Ur5(), cell, {lm}).Check(kUp);
  EXPECT_TRUE(r.in_collision);
  EXPECT_EQ(r.body_a, "base");
}

TEST(CollisionModel, ConcurrentChecksAgreeWithSequential) {
  CellModel cell;
  cell.gripper = DemoGripper();
  cell.workpiece_types.push_back(BoxType());
  cell.obstacles.push_back(Block("table", {1.6, 1.2, 0.05}, {0.2, 0, -0.025}));
  cell.obstacles.push_back(Block("post", {0.06, 0.06, 0.35}, {0.45, 0.02, 0.175}));
  cell.allowed_collisions.emplace_back("base", "table");
  const CollisionModel model(Ur5Tool(), cell);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  std::vector<Joints> qs(4000);
  for (auto& q : qs) {
    for (int j = 0; j < 6; ++j) q[j] = u(rng);
  }
  std::vector<std::string> expected(qs.size());
  for (size_t i = 0; i < qs.size(); ++i) {
    const auto r = model.Check(qs[i], i % 2 ? "box" : "");
    expected[i] = r.body_a + "|" + r.body_b;
  }
  std::vector<int> mismatches(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (size_t k = 0; k < qs.size(); ++k) {
        const size_t i = (k * 7 + t * 1013) % qs.size();
        const auto r = model.Check(qs[i], i % 2 ? "box" : "");
        mismatches[t] += (r.body_a + "|" + r.body_b) != expected[i];
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
  // The sample holds both answers, so the comparison means something.
  const auto n_free = std::count(expected.begin(), expected.end(), "|");
  EXPECT_GT(n_free, 100);
  EXPECT_LT(n_free, static_cast<long>(qs.size()) - 100);
}

}  // namespace
}  // namespace cellplan::collision
