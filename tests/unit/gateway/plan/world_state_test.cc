#include "gateway/plan/world_state.h"

#include <gtest/gtest.h>

#include <optional>

#include "gateway/pose_math.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

Eigen::Matrix4d At(double x, double y, double z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = posemath::RpyToMatrix(M_PI, 0, 0);
  m.block<3, 1>(0, 3) = Eigen::Vector3d(x, y, z);
  return m;
}

// Three workpieces a, b, c on the tray at x = 0.1, 0.2, 0.3; two put-down poses each (candidate
// k uses pose k), slots at y = 0.5 + 0.1 k.
// With `linear`: every candidate has an approach and a retreat (IkCandidate.approach_config,
// retreat_config), so each pick is transfer, approach, retreat.
struct Fixture {
  pb::Task task;
  pb::CellModel cell;
  std::optional<PickGraph> graph;
  explicit Fixture(bool linear = false) {
    std::vector<pb::WorkpieceSolution> sols;
    for (int i = 0; i < 3; ++i) {
      auto* w = task.add_workpieces();
      w->set_id(std::string(1, static_cast<char>('a' + i)));
      w->set_symmetry(1);
      posemath::ToProto(At(0.1 * (i + 1), -0.3, 0.04), w->add_grasp_poses());
      pb::WorkpieceSolution s;
      s.set_id(w->id());
      pb::IkCandidate* g = s.add_grasp();
      g->set_pose_index(0);
      if (linear) {
        g->mutable_approach_config()->add_q(0);
        g->mutable_retreat_config()->add_q(0);
      }
      for (int k = 0; k < 2; ++k) {
        posemath::ToProto(At(0.1 * (i + 1), 0.5 + 0.1 * k, 0.06), w->add_putaway_poses());
        pb::IkCandidate* p = s.add_putaway();
        p->set_pose_index(k);
        if (linear) {
          p->mutable_approach_config()->add_q(0);
          p->mutable_retreat_config()->add_q(0);
        }
      }
      s.set_feasible(true);
      sols.push_back(s);
    }
    auto* t = cell.add_workpiece_types();
    t->set_name("box");
    // The piece's frame 1 cm below the TCP.
    Eigen::Matrix4d off = Eigen::Matrix4d::Identity();
    off(2, 3) = 0.01;
    posemath::ToProto(off, t->mutable_grasp_offset());
    graph.emplace(task, std::vector<std::string>(3, "box"), std::move(sols));
  }
};

std::vector<std::string> Ids(const std::vector<pb::PresentWorkpiece>& v) {
  std::vector<std::string> out;
  for (const auto& w : v) out.push_back(w.id());
  return out;
}

double Coord(const pb::PresentWorkpiece& w, int row) { return w.pose().m(4 * row + 3); }

TEST(WorldState, TrayPiecesArePresentExceptTheOneAboutToBeGrasped) {
  Fixture f;
  WorldState w(*f.graph, f.cell);
  const Arc to_b{NodeId::Start(), NodeId::Grasp(1, 0)};
  const auto present = w.PresentDuring(to_b, pb::SEGMENT_KIND_TRANSFER);
  EXPECT_EQ(Ids(present), (std::vector<std::string>{"a", "c"}));
  EXPECT_EQ(present[0].type(), "box");
  // The workpiece frame: the grasp TCP pose times the type's grasp offset (tool z points down).
  EXPECT_NEAR(Coord(present[0], 0), 0.1, 1e-12);
  EXPECT_NEAR(Coord(present[0], 2), 0.03, 1e-12);
  // The move to the end has everything present.
  EXPECT_EQ(Ids(w.PresentDuring({NodeId::Start(), NodeId::End()}, pb::SEGMENT_KIND_TRANSFER)).size(), 3u);
}

TEST(WorldState, HeldPieceIsNotPresentAndPlacedOnesAreAtTheirPutDown) {
  Fixture f;
  WorldState w(*f.graph, f.cell);
  const std::string empty_key = w.Key();
  w.Apply({NodeId::Start(), NodeId::Grasp(1, 0)});
  EXPECT_EQ(w.held(), 1);
  const Arc carry{NodeId::Grasp(1, 0), NodeId::Putaway(1, 1)};
  EXPECT_EQ(Ids(w.PresentDuring(carry, pb::SEGMENT_KIND_TRANSFER)), (std::vector<std::string>{"a", "c"}));
  w.Apply(carry);
  EXPECT_EQ(w.held(), -1);
  const auto after = w.PresentDuring({NodeId::Putaway(1, 1), NodeId::Grasp(0, 0)}, pb::SEGMENT_KIND_TRANSFER);
  ASSERT_EQ(Ids(after), (std::vector<std::string>{"b", "c"}));
  EXPECT_NEAR(Coord(after[0], 1), 0.6, 1e-12);  // put-down candidate 1: y = 0.6
  EXPECT_NE(w.Key(), empty_key);
  // The same history, another put-down candidate: another world.
  WorldState other(*f.graph, f.cell);
  other.Apply({NodeId::Start(), NodeId::Grasp(1, 0)});
  other.Apply({NodeId::Grasp(1, 0), NodeId::Putaway(1, 0)});
  EXPECT_NE(other.Key(), w.Key());
}

TEST(WorldState, APutBackPieceIsAnObstacleAtItsGrasp) {
  Fixture f;
  WorldState w(*f.graph, f.cell);
  w.Apply({NodeId::Start(), NodeId::Grasp(2, 0)});
  const std::string held_key = w.Key();
  w.PutBack();
  EXPECT_EQ(w.held(), -1);
  EXPECT_NE(w.Key(), held_key);
  const auto present = w.PresentDuring({NodeId::Grasp(2, 0), NodeId::Grasp(0, 0)}, pb::SEGMENT_KIND_TRANSFER);
  ASSERT_EQ(Ids(present), (std::vector<std::string>{"b", "c"}));
  EXPECT_NEAR(Coord(present[1], 0), 0.3, 1e-12);
  EXPECT_NEAR(Coord(present[1], 1), -0.3, 1e-12);
}

// With approach and retreat (issue #15): the piece about to be grasped is an obstacle for the
// transfer to its pre-grasp pose and not for the fingers from grasp_approach on; the piece just
// put down is one from put_retreat on, the held one never.
TEST(WorldState, LinearMovesSeeThePiecesOfTheirPhase) {
  Fixture f(/*linear=*/true);
  WorldState w(*f.graph, f.cell);
  const Arc to_b{NodeId::Start(), NodeId::Grasp(1, 0)};
  EXPECT_EQ(Ids(w.PresentDuring(to_b, pb::SEGMENT_KIND_TRANSFER)),
            (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(Ids(w.PresentDuring(to_b, pb::SEGMENT_KIND_GRASP_APPROACH)),
            (std::vector<std::string>{"a", "c"}));
  EXPECT_EQ(Ids(w.PresentDuring(to_b, pb::SEGMENT_KIND_GRASP_RETREAT)),
            (std::vector<std::string>{"a", "c"}));
  w.Apply(to_b);
  const Arc carry{NodeId::Grasp(1, 0), NodeId::Putaway(1, 1)};
  for (const auto kind : {pb::SEGMENT_KIND_TRANSFER, pb::SEGMENT_KIND_PUT_APPROACH})
    EXPECT_EQ(Ids(w.PresentDuring(carry, kind)), (std::vector<std::string>{"a", "c"})) << kind;
  const auto released = w.PresentDuring(carry, pb::SEGMENT_KIND_PUT_RETREAT);
  ASSERT_EQ(Ids(released), (std::vector<std::string>{"a", "c", "b"}));
  EXPECT_NEAR(Coord(released[2], 1), 0.6, 1e-12);  // at its put-down (candidate 1: y = 0.6)
  // The world after the move is the one put_retreat saw.
  w.Apply(carry);
  EXPECT_EQ(Ids(w.PresentDuring({NodeId::Putaway(1, 1), NodeId::End()}, pb::SEGMENT_KIND_TRANSFER)),
            (std::vector<std::string>{"a", "b", "c"}));
}

}  // namespace
}  // namespace cellplan::gateway::plan
