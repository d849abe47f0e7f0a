// The IK service's approach and retreat check (issue #15): every candidate carries the
// configurations at both ends of its linear moves, on its own branch, and a candidate whose
// linear move is infeasible is dropped with the reason.
#include <gtest/gtest.h>

#include <cmath>

#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/kinematics/cartesian_line.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "common/status/status.h"
#include "services/ik/lib/solve_workpieces.h"
#include "tests/unit/ik/demo_workpieces.h"

namespace cellplan::ik {
namespace {

using cellplan::v1::SolveWorkpiecesRequest;
using testing::DemoWorkpiece;
using testing::MakeWorkpiece;
using testing::ToolDownPose;

const config::CellFile& DemoCell() {
  static const config::CellFile cell =
      config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml");
  return cell;
}

cellplan::v1::LinearMoves Moves(double approach, double retreat, Eigen::Vector3d dir = {0, 0, 1}) {
  cellplan::v1::LinearMoves m;
  m.set_approach(approach);
  m.set_retreat(retreat);
  for (int k = 0; k < 3; ++k) m.add_retreat_direction(dir[k]);
  return m;
}

SolveWorkpiecesRequest Request(std::vector<cellplan::v1::WorkpieceRequest> wps) {
  SolveWorkpiecesRequest req;
  *req.mutable_robot() = DemoCell().robot;
  *req.mutable_cell() = DemoCell().cell;
  for (auto& w : wps) *req.add_workpieces() = std::move(w);
  return req;
}

kinematics::Joints Q(const cellplan::v1::JointConfig& c) { return kinematics::JointsFromProto(c, "q"); }

TEST(IkLinearMoves, CandidatesCarryTheirApproachStartAndRetreatEndOnTheirLine) {
  std::vector<cellplan::v1::WorkpieceRequest> wps;
  for (int i = 0; i < 6; ++i) {
    wps.push_back(DemoWorkpiece(i));
    *wps.back().mutable_linear() = Moves(0.05, 0.05);
  }
  WorkpieceSolver solver;
  const auto resp = solver.Solve(Request(wps));
  const kinematics::RobotModel robot = kinematics::RobotFromProto(DemoCell().robot);
  const auto cm = collision::CollisionModelFromProto(DemoCell().robot, DemoCell().cell);
  for (const auto& sol : resp.workpieces()) {
    ASSERT_TRUE(sol.feasible()) << sol.reason();
    for (const auto* side : {&sol.grasp(), &sol.putaway()}) {
      for (const auto& c : *side) {
        ASSERT_TRUE(c.has_approach_config());
        ASSERT_TRUE(c.has_retreat_config());
        const kinematics::Joints q = Q(c.config());
        const Eigen::Isometry3d at = kinematics::ForwardKinematics(robot, q);
        // Approach start: 5 cm back along the tool z; retreat end: 5 cm up; same orientation.
        const Eigen::Isometry3d pre = kinematics::ForwardKinematics(robot, Q(c.approach_config()));
        const Eigen::Isometry3d post = kinematics::ForwardKinematics(robot, Q(c.retreat_config()));
        EXPECT_LT((pre.translation() - (at.translation() - 0.05 * at.linear().col(2))).norm(), 1e-6);
        EXPECT_LT((post.translation() - (at.translation() + Eigen::Vector3d(0, 0, 0.05))).norm(), 1e-6);
        EXPECT_LT(kinematics::ComparePoses(pre, at).rotation, 1e-6);
        // The same branch: tracing the line from the candidate arrives at exactly these ends.
        const kinematics::LineTrace t = kinematics::TraceLine(robot, q, post);
        ASSERT_TRUE(t.ok) << t.reason;
        EXPECT_LT((t.q.back() - Q(c.retreat_config())).cwiseAbs().maxCoeff(), 1e-6);
        EXPECT_FALSE(cm->Check(Q(c.approach_config()), side == &sol.grasp() ? "" : "box").in_collision);
      }
    }
  }
}

TEST(IkLinearMoves, ZeroTurnsAMoveOffAndNoLinearGivesNoEnds) {
  auto w = DemoWorkpiece(0);
  *w.mutable_linear() = Moves(0.05, 0.0);
  auto plain = DemoWorkpiece(1);
  WorkpieceSolver solver;
  const auto resp = solver.Solve(Request({w, plain}));
  ASSERT_GT(resp.workpieces(0).grasp_size(), 0);
  for (const auto& c : resp.workpieces(0).grasp()) {
    EXPECT_TRUE(c.has_approach_config());
    EXPECT_FALSE(c.has_retreat_config());
  }
  for (const auto& c : resp.workpieces(1).grasp()) {
    EXPECT_FALSE(c.has_approach_config());
    EXPECT_FALSE(c.has_retreat_config());
  }
}

TEST(IkLinearMoves, ARetreatIntoThePostDropsTheCandidateWithTheReason) {
  // Beside the post (x 0.42..0.48, y -0.01..0.05, up to z 0.35), tool down; the retreat goes
  // 10 cm sideways, straight into it.
  auto w = MakeWorkpiece("beside_post", ToolDownPose(0.45, 0.14, 0.10, 0),
                         ToolDownPose(0.30, 0.175, 0.06, 0));
  w.set_symmetry(1);
  auto ok = w;
  ok.set_id("away_from_post");
  *w.mutable_linear() = Moves(0.0, 0.10, {0, -1, 0});
  *ok.mutable_linear() = Moves(0.0, 0.10, {0, 1, 0});
  WorkpieceSolver solver;
  const auto resp = solver.Solve(Request({w, ok}));
  const auto& into = resp.workpieces(0);
  EXPECT_GT(resp.workpieces(1).grasp_size(), 0) << resp.workpieces(1).reason();
  EXPECT_EQ(into.grasp_size(), 0);
  EXPECT_FALSE(into.feasible());
  bool named = false;
  for (const auto& r : into.grasp_rejected()) {
    if (r.reason() != cellplan::v1::LINEAR_MOVE) continue;
    EXPECT_EQ(r.detail().rfind("grasp retreat: ", 0), 0u) << r.detail();
    named |= r.detail().find("post") != std::string::npos;
    EXPECT_EQ(r.config().q_size(), 6);
  }
  EXPECT_TRUE(named);
  EXPECT_NE(into.reason().find("linear move"), std::string::npos) << into.reason();
}

TEST(IkLinearMoves, BadValuesNameTheField) {
  WorkpieceSolver solver;
  const auto expect = [&](cellplan::v1::LinearMoves m, const std::string& field) {
    auto w = DemoWorkpiece(0);
    *w.mutable_linear() = m;
    try {
      solver.Solve(Request({w}));
      ADD_FAILURE() << "no error for " << field;
    } catch (const StatusError& e) {
      EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
      EXPECT_EQ(e.status().field, field) << e.what();
    }
  };
  expect(Moves(-0.01, 0.05), "workpieces[0].linear.approach");
  expect(Moves(0.05, NAN), "workpieces[0].linear.retreat");
  expect(Moves(0.05, 0.05, {0, 0, 0}), "workpieces[0].linear.retreat_direction");
  cellplan::v1::LinearMoves no_dir;
  no_dir.set_retreat(0.05);
  expect(no_dir, "workpieces[0].linear.retreat_direction");
}

// A tool-down grasp's approach and its retreat straight up are one line (issue #15's cost on the
// real UR5): it is traced once and the open-handed context the approach found free is not checked
// again. Nothing changes: the same candidates, rejections and blockers as with a retreat tilted by
// 1e-6 rad (a line 50 nm away, traced and checked on its own), on a dense tray where many grasps
// are blocked by neighbours.
TEST(IkLinearMoves, ARetreatOnTheApproachLineGivesTheAnswersOfItsOwnTrace) {
  const auto solve = [](const Eigen::Vector3d& up) {
    std::vector<cellplan::v1::WorkpieceRequest> wps;
    for (int i = 0; i < 16; ++i) {
      wps.push_back(DemoWorkpiece(i));
      *wps.back().mutable_linear() = Moves(0.05, 0.05, up);
    }
    SolveWorkpiecesRequest req = Request(wps);
    for (const auto& w : wps) {
      auto* p = req.add_tray();
      p->set_id(w.id());
      p->set_type("box");
      *p->mutable_pose() = w.grasp_poses(0);
    }
    WorkpieceSolver solver;
    return solver.Solve(req);
  };
  const auto shared = solve({0, 0, 1});
  const auto own = solve(Eigen::Vector3d(0, 1e-6, 1).normalized());
  ASSERT_EQ(shared.workpieces_size(), own.workpieces_size());
  int blocked = 0, candidates = 0, linear_rejected = 0;
  for (int w = 0; w < shared.workpieces_size(); ++w) {
    const auto& a = shared.workpieces(w);
    const auto& b = own.workpieces(w);
    for (const auto& [x, y] : {std::pair{&a.grasp(), &b.grasp()}, std::pair{&a.putaway(), &b.putaway()}}) {
      ASSERT_EQ(x->size(), y->size()) << a.id();
      for (int c = 0; c < x->size(); ++c) {
        EXPECT_EQ(x->Get(c).branch(), y->Get(c).branch());
        ASSERT_EQ(x->Get(c).blocked_by_size(), y->Get(c).blocked_by_size()) << a.id();
        for (int k = 0; k < x->Get(c).blocked_by_size(); ++k)
          EXPECT_EQ(x->Get(c).blocked_by(k), y->Get(c).blocked_by(k));
        EXPECT_LT((Q(x->Get(c).retreat_config()) - Q(y->Get(c).retreat_config())).cwiseAbs().maxCoeff(), 1e-4);
        blocked += x->Get(c).blocked_by_size() > 0;
        ++candidates;
      }
    }
    for (const auto& [x, y] : {std::pair{&a.grasp_rejected(), &b.grasp_rejected()},
                               std::pair{&a.putaway_rejected(), &b.putaway_rejected()}}) {
      ASSERT_EQ(x->size(), y->size()) << a.id();
      for (int r = 0; r < x->size(); ++r) {
        EXPECT_EQ(x->Get(r).reason(), y->Get(r).reason());
        EXPECT_EQ(x->Get(r).detail(), y->Get(r).detail());
        linear_rejected += x->Get(r).reason() == cellplan::v1::LINEAR_MOVE;
      }
    }
  }
  // Blocked grasps occur, so the blockers along the shared line are compared too.
  EXPECT_GT(blocked, 10);
  EXPECT_LT(blocked, candidates);
  (void)linear_rejected;
}

}  // namespace
}  // namespace cellplan::ik
