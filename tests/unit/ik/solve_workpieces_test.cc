#include "services/ik/lib/solve_workpieces.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "common/status/status.h"
#include "tests/unit/ik/demo_workpieces.h"

namespace cellplan::ik {
namespace {

using cellplan::v1::SolveWorkpiecesRequest;
using cellplan::v1::SolveWorkpiecesResponse;
using testing::DemoWorkpiece;
using testing::MakeWorkpiece;
using testing::ToolDownPose;

const config::CellFile& DemoCell() {
  static const config::CellFile cell =
      config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml");
  return cell;
}

SolveWorkpiecesRequest DemoRequest(int n) {
  SolveWorkpiecesRequest req;
  *req.mutable_robot() = DemoCell().robot;
  *req.mutable_cell() = DemoCell().cell;
  for (int i = 0; i < n; ++i) *req.add_workpieces() = DemoWorkpiece(i);
  return req;
}

void ExpectInvalid(WorkpieceSolver& solver, const SolveWorkpiecesRequest& req,
                   const std::string& field) {
  try {
    solver.Solve(req);
    ADD_FAILURE() << "no error, expected one naming " << field;
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument) << e.what();
    EXPECT_EQ(e.status().field, field) << e.what();
  }
}

Eigen::Isometry3d Pose(const cellplan::v1::Pose& p) { return kinematics::PoseFromProto(p, "p"); }

// Every candidate reproduces its (symmetry-turned) pose and is collision-free in its context.
void CheckCandidates(const cellplan::v1::WorkpieceRequest& wp,
                     const cellplan::v1::WorkpieceSolution& sol,
                     const kinematics::RobotModel& robot, const collision::CollisionModel& cm) {
  const int sym = wp.symmetry() <= 1 ? 1 : static_cast<int>(wp.symmetry());
  const auto check = [&](const auto& cands, const auto& poses, const std::string& holding) {
    for (const auto& c : cands) {
      const kinematics::Joints q = kinematics::JointsFromProto(c.config(), "q");
      const Eigen::Isometry3d want =
          Pose(poses.Get(c.pose_index())) *
          Eigen::AngleAxisd(2 * M_PI * c.symmetry_step() / sym, Eigen::Vector3d::UnitZ());
      const kinematics::PoseError e =
          kinematics::ComparePoses(kinematics::ForwardKinematics(robot, q), want);
      ASSERT_LE(e.position, 1e-6);
      ASSERT_LE(e.rotation, 1e-6);
      ASSERT_TRUE(((q - robot.lower).array() >= 0).all() && ((robot.upper - q).array() >= 0).all());
      // A put-down is the rest pose of the put approach: the piece rests on the fixture (#15).
      collision::CheckOptions o;
      o.holding = holding;
      o.allow_phases =
          holding.empty() ? 0u : collision::PhaseBit(cellplan::v1::SEGMENT_KIND_PUT_APPROACH);
      const collision::CollisionResult r = cm.Check(q, o);
      ASSERT_FALSE(r.in_collision) << r.body_a << " with " << r.body_b;
    }
  };
  check(sol.grasp(), wp.grasp_poses(), "");
  check(sol.putaway(), wp.putaway_poses(), wp.type());
}

TEST(SolveWorkpieces, DemoBatchIsFeasibleAndCandidatesAreValid) {
  WorkpieceSolver solver;
  const SolveWorkpiecesRequest req = DemoRequest(40);
  const SolveWorkpiecesResponse resp = solver.Solve(req);
  ASSERT_EQ(resp.workpieces_size(), 40);
  EXPECT_FALSE(resp.cell_hash().empty());
  EXPECT_EQ(resp.cell_hash(), config::CellContentHash(req.robot(), req.cell()));
  const kinematics::RobotModel robot = kinematics::RobotFromProto(req.robot());
  const auto cm_ptr = collision::CollisionModelFromProto(req.robot(), req.cell());
  const collision::CollisionModel& cm = *cm_ptr;
  bool saw_step1 = false, saw_collision_reject = false;
  for (int i = 0; i < 40; ++i) {
    const auto& sol = resp.workpieces(i);
    EXPECT_EQ(sol.id(), req.workpieces(i).id());
    EXPECT_TRUE(sol.feasible()) << sol.id() << ": " << sol.reason();
    EXPECT_TRUE(sol.reason().empty());
    CheckCandidates(req.workpieces(i), sol, robot, cm);
    for (const auto& c : sol.grasp()) saw_step1 |= (c.symmetry_step() == 1);
    for (const auto& r : sol.grasp_rejected()) {
      EXPECT_NE(r.reason(), cellplan::v1::REJECT_UNSPECIFIED);
      if (r.reason() == cellplan::v1::CELL_COLLISION) {
        saw_collision_reject = true;
        EXPECT_EQ(r.detail().rfind("collision: ", 0), 0u) << r.detail();
        EXPECT_EQ(r.config().q_size(), 6);
      }
    }
  }
  EXPECT_TRUE(saw_step1);
  // Tool-down grasps just above the tray: some branches put the elbow or wrist into the table.
  EXPECT_TRUE(saw_collision_reject);
}

TEST(SolveWorkpieces, UnreachableWorkpieceIsReportedNotFailed) {
  WorkpieceSolver solver;
  SolveWorkpiecesRequest req = DemoRequest(2);
  *req.add_workpieces() =
      MakeWorkpiece("far", ToolDownPose(2.0, 0.0, 0.04, 0), ToolDownPose(0.3, 0.175, 0.06, 0));
  const SolveWorkpiecesResponse resp = solver.Solve(req);
  ASSERT_EQ(resp.workpieces_size(), 3);
  EXPECT_TRUE(resp.workpieces(0).feasible());
  const auto& far = resp.workpieces(2);
  EXPECT_FALSE(far.feasible());
  EXPECT_EQ(far.grasp_size(), 0);
  EXPECT_GT(far.putaway_size(), 0);
  EXPECT_NE(far.reason().find("grasp"), std::string::npos) << far.reason();
  EXPECT_NE(far.reason().find("out of reach"), std::string::npos) << far.reason();
  ASSERT_GT(far.grasp_rejected_size(), 0);
  for (const auto& r : far.grasp_rejected()) EXPECT_EQ(r.reason(), cellplan::v1::OUT_OF_REACH);
}

TEST(SolveWorkpieces, GraspInsideThePostCollidesWithThePost) {
  WorkpieceSolver solver;
  SolveWorkpiecesRequest req = DemoRequest(0);
  *req.add_workpieces() =
      MakeWorkpiece("in_post", ToolDownPose(0.45, 0.02, 0.20, 0), ToolDownPose(0.3, 0.175, 0.06, 0));
  const SolveWorkpiecesResponse resp = solver.Solve(req);
  const auto& sol = resp.workpieces(0);
  EXPECT_FALSE(sol.feasible());
  EXPECT_EQ(sol.grasp_size(), 0);
  bool names_post = false;
  for (const auto& r : sol.grasp_rejected()) {
    if (r.reason() == cellplan::v1::CELL_COLLISION) {
      names_post |= r.detail().find("post") != std::string::npos;
    }
  }
  EXPECT_TRUE(names_post);
  EXPECT_NE(sol.reason().find("cell collision"), std::string::npos) << sol.reason();
}

// A small ball exactly where the workpiece sits: it is "the workpiece" at the grasp (the open
// fingers straddle it), but the held piece hits it at a put-down.
TEST(SolveWorkpieces, GraspIsEmptyHandedPutDownHoldsTheType) {
  WorkpieceSolver solver;
  SolveWorkpiecesRequest req = DemoRequest(0);
  cellplan::v1::CellModel& cell = *req.mutable_cell();
  cell.clear_obstacles();
  cell.clear_allowed_collisions();
  auto* ball = cell.add_obstacles();
  ball->set_name("ball");
  ball->mutable_shape()->mutable_sphere()->set_radius(0.008);
  kinematics::PoseToProto(Eigen::Isometry3d(Eigen::Translation3d(0.4, 0.3, 0.3)),
                          ball->mutable_pose());
  const Eigen::Isometry3d at_ball = ToolDownPose(0.4, 0.3, 0.3, 0);
  *req.add_workpieces() = MakeWorkpiece("w", at_ball, at_ball);
  const SolveWorkpiecesResponse resp = solver.Solve(req);
  const auto& sol = resp.workpieces(0);
  EXPECT_GT(sol.grasp_size(), 0);
  EXPECT_EQ(sol.putaway_size(), 0);
  EXPECT_FALSE(sol.feasible());
  bool held_hits_ball = false;
  for (const auto& r : sol.putaway_rejected()) {
    held_hits_ball |= r.detail().find("held") != std::string::npos &&
                      r.detail().find("ball") != std::string::npos;
  }
  EXPECT_TRUE(held_hits_ball);
  EXPECT_NE(sol.reason().find("put-down"), std::string::npos) << sol.reason();
}

// Tool-down poses close to the base column: some branches fold the gripper into the arm itself.
TEST(SolveWorkpieces, SelfCollisionIsReportedAsSuch) {
  WorkpieceSolver solver;
  SolveWorkpiecesRequest req = DemoRequest(0);
  int i = 0;
  for (double x : {0.15, 0.2, 0.25}) {
    for (double z : {0.1, 0.3, 0.5}) {
      *req.add_workpieces() = MakeWorkpiece("near" + std::to_string(i++), ToolDownPose(x, 0.1, z, 0),
                                            ToolDownPose(x, 0.1, z, 0));
    }
  }
  const SolveWorkpiecesResponse resp = solver.Solve(req);
  int self = 0;
  for (const auto& w : resp.workpieces()) {
    for (const auto& r : w.grasp_rejected()) {
      if (r.reason() != cellplan::v1::SELF_COLLISION) continue;
      ++self;
      EXPECT_EQ(r.detail().rfind("collision: ", 0), 0u);
    }
  }
  EXPECT_GT(self, 0);
}

TEST(SolveWorkpieces, BadInputNamesTheField) {
  WorkpieceSolver solver;
  {
    SolveWorkpiecesRequest req = DemoRequest(3);
    req.mutable_workpieces(1)->mutable_grasp_poses(0)->set_m(0, 2.0);  // scaled rotation
    ExpectInvalid(solver, req, "workpieces[1].grasp_poses[0]");
  }
  {
    SolveWorkpiecesRequest req = DemoRequest(3);
    req.mutable_workpieces(2)->mutable_putaway_poses(0)->set_m(
        3, std::numeric_limits<double>::quiet_NaN());
    ExpectInvalid(solver, req, "workpieces[2].putaway_poses[0]");
  }
  {
    SolveWorkpiecesRequest req = DemoRequest(3);
    req.mutable_workpieces(2)->set_id("wp0");
    ExpectInvalid(solver, req, "workpieces[2].id");
    req.mutable_workpieces(2)->set_id("");
    ExpectInvalid(solver, req, "workpieces[2].id");
  }
  {
    SolveWorkpiecesRequest req = DemoRequest(2);
    req.mutable_workpieces(1)->set_type("sphere");
    ExpectInvalid(solver, req, "workpieces[1].type");
  }
  {
    SolveWorkpiecesRequest req = DemoRequest(2);
    req.mutable_workpieces(0)->clear_grasp_poses();
    ExpectInvalid(solver, req, "workpieces[0].grasp_poses");
  }
  {
    // Over a cap is RESOURCE_EXHAUSTED (not malformed), named and refused before any work.
    SolveWorkpiecesRequest req = DemoRequest(2);
    req.mutable_workpieces(0)->set_symmetry(100000);
    try {
      solver.Solve(req);
      ADD_FAILURE() << "symmetry 100000 accepted";
    } catch (const StatusError& e) {
      EXPECT_EQ(e.status().code, StatusCode::kResourceExhausted) << e.what();
      EXPECT_EQ(e.status().field, "workpieces[0].symmetry");
    }
  }
  {
    SolveWorkpiecesRequest req = DemoRequest(1);
    req.mutable_robot()->add_dh();
    ExpectInvalid(solver, req, "robot.dh");
  }
  {
    SolveWorkpiecesRequest req = DemoRequest(1);
    req.mutable_robot()->set_preset("ur99");
    ExpectInvalid(solver, req, "robot.preset");
  }
  {
    SolveWorkpiecesRequest req = DemoRequest(1);
    req.mutable_options()->set_position_tolerance(-1);
    ExpectInvalid(solver, req, "options.position_tolerance");
  }
  {
    SolveWorkpiecesRequest req = DemoRequest(1);
    req.mutable_cell()->set_safety_margin(-0.1);
    try {
      solver.Solve(req);
      ADD_FAILURE();
    } catch (const StatusError& e) {
      EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
      EXPECT_EQ(e.status().field.rfind("cell", 0), 0u) << e.what();
    }
  }
}

TEST(SolveWorkpieces, ModelCacheByContent) {
  WorkpieceSolver solver(SolverOptions{.cache_capacity = 2, .threads = 1});
  SolveWorkpiecesRequest req = DemoRequest(1);
  const std::string h1 = solver.Solve(req).cell_hash();
  solver.Solve(req);
  EXPECT_EQ(solver.cache().misses(), 1u);
  EXPECT_EQ(solver.cache().hits(), 1u);
  req.mutable_cell()->mutable_obstacles(4)->set_name("mast");  // different content
  const std::string h2 = solver.Solve(req).cell_hash();
  EXPECT_NE(h1, h2);
  EXPECT_EQ(solver.cache().misses(), 2u);
  req.mutable_cell()->mutable_obstacles(4)->set_name("pole");
  solver.Solve(req);
  EXPECT_EQ(solver.cache().size(), 2u);  // LRU bound
  EXPECT_EQ(solver.cache().misses(), 3u);
}

TEST(SolveWorkpieces, SceneByHashAloneIsUnknownUntilSentOnce) {
  WorkpieceSolver solver(SolverOptions{.cache_capacity = 2, .threads = 1});
  const SolveWorkpiecesRequest full = DemoRequest(2);
  SolveWorkpiecesRequest by_hash = full;
  by_hash.clear_robot();
  by_hash.clear_cell();
  by_hash.set_scene_hash(config::CellContentHash(full.robot(), full.cell()));
  SolveWorkpiecesResponse r = solver.Solve(by_hash);
  EXPECT_EQ(r.scene(), cellplan::v1::SCENE_UNKNOWN);
  EXPECT_EQ(r.workpieces_size(), 0);
  SolveWorkpiecesResponse a = solver.Solve(full);
  EXPECT_EQ(a.scene(), cellplan::v1::SCENE_OK);
  SolveWorkpiecesResponse b = solver.Solve(by_hash);
  EXPECT_EQ(b.scene(), cellplan::v1::SCENE_OK);
  a.clear_solve_ms();
  b.clear_solve_ms();
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());  // the same answer by hash
  SolveWorkpiecesRequest wrong = full;
  wrong.set_scene_hash("00000000deadbeef");
  ExpectInvalid(solver, wrong, "scene_hash");
  // Evicted (capacity 2): unknown again, the caller sends it again.
  for (const char* name : {"mast", "pole"}) {
    SolveWorkpiecesRequest other = full;
    other.mutable_cell()->mutable_obstacles(4)->set_name(name);
    solver.Solve(other);
  }
  EXPECT_EQ(solver.Solve(by_hash).scene(), cellplan::v1::SCENE_UNKNOWN);
}

TEST(SolveWorkpieces, TheCellsNameIsNotPartOfTheScene) {
  WorkpieceSolver solver(SolverOptions{.cache_capacity = 2, .threads = 1});
  SolveWorkpiecesRequest req = DemoRequest(1);
  const std::string h1 = solver.Solve(req).cell_hash();
  req.mutable_cell()->set_name("renamed");
  EXPECT_EQ(solver.Solve(req).cell_hash(), h1);
  EXPECT_EQ(solver.cache().misses(), 1u);
  EXPECT_EQ(solver.cache().hits(), 1u);
}

TEST(SolveWorkpieces, ThreadedResultEqualsSequential) {
  WorkpieceSolver one(SolverOptions{.cache_capacity = 4, .threads = 1});
  WorkpieceSolver two(SolverOptions{.cache_capacity = 4, .threads = 2});
  const SolveWorkpiecesRequest req = DemoRequest(12);
  SolveWorkpiecesResponse a = one.Solve(req), b = two.Solve(req);
  a.clear_solve_ms();
  b.clear_solve_ms();
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());
}

}  // namespace
}  // namespace cellplan::ik
