// Grasps blocked by tray neighbours (issue #15): which pieces can ever be picked, the reasons that
// name the blockers, and the node precedence the sequencer gets.
#include "gateway/plan/tray_blockers.h"

#include <gtest/gtest.h>

#include "gateway/plan/sequencer_stage.h"
#include "stage_fixture.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

// One workpiece per id; grasps[k] lists the blockers of grasp k. `feasible` false: IK found none.
struct Piece {
  std::string id;
  std::vector<std::vector<std::string>> grasps;
  bool feasible = true;
};

void Build(const std::vector<Piece>& pieces, pb::Task* task, IkResult* ik) {
  for (size_t i = 0; i < pieces.size(); ++i) {
    task->add_workpieces()->set_id(pieces[i].id);
    pb::WorkpieceSolution s;
    s.set_id(pieces[i].id);
    for (const auto& blockers : pieces[i].grasps) {
      auto* c = s.add_grasp();
      for (const auto& b : blockers) c->add_blocked_by(b);
    }
    s.add_putaway();
    s.set_feasible(pieces[i].feasible);
    if (!pieces[i].feasible) {
      s.clear_grasp();
      s.set_reason("no valid grasp configuration: 4 out of reach");
      ik->unreachable.push_back({static_cast<int>(i), s.reason()});
    }
    ik->feasible.push_back(pieces[i].feasible);
    ik->solutions.push_back(s);
  }
}

TEST(TrayBlockers, PiecesBlockedByWhatNeverLeavesAreNamedTheRestKeepTheirUsableGrasps) {
  pb::Task task;
  IkResult ik;
  Build({{"a", {{"b"}}},             // picked after b
         {"b", {{}}},
         {"c", {{"d"}}},             // c and d block each other: a cycle
         {"d", {{"c"}, {"c", "b"}}},
         {"x", {}, false},           // no grasp at all: never leaves the tray
         {"e", {{"x"}}},             // blocked by x only
         {"f", {{"x"}, {}, {"a"}}}},  // one grasp waits for x (removed), the others are fine
        &task, &ik);
  ResolveBlockers(task, &ik);
  EXPECT_EQ(ik.feasible, (std::vector<bool>{true, true, false, false, false, false, true}));
  ASSERT_EQ(ik.unreachable.size(), 4u);
  // Task order, each naming its blockers and why they stay.
  EXPECT_EQ(ik.unreachable[0].first, 2);
  EXPECT_NE(ik.unreachable[0].second.find("d (blocked in turn: a cycle of blockers)"), std::string::npos)
      << ik.unreachable[0].second;
  EXPECT_EQ(ik.unreachable[1].first, 3);
  EXPECT_NE(ik.unreachable[1].second.find("c (blocked in turn"), std::string::npos) << ik.unreachable[1].second;
  EXPECT_EQ(ik.unreachable[1].second.find("b ("), std::string::npos) << "b is picked: " << ik.unreachable[1].second;
  EXPECT_EQ(ik.unreachable[2].first, 4);  // x: IK's own reason, unchanged
  EXPECT_EQ(ik.unreachable[2].second, "no valid grasp configuration: 4 out of reach");
  EXPECT_EQ(ik.unreachable[3].first, 5);
  EXPECT_NE(ik.unreachable[3].second.find("x (never picked: no valid grasp configuration"), std::string::npos)
      << ik.unreachable[3].second;
  EXPECT_EQ(ik.solutions[0].grasp_size(), 1);
  ASSERT_EQ(ik.solutions[6].grasp_size(), 2);  // f: the grasp waiting for x is gone
  EXPECT_EQ(ik.solutions[6].grasp(0).blocked_by_size(), 0);
  EXPECT_EQ(ik.solutions[6].grasp(1).blocked_by(0), "a");
}

TEST(TrayBlockers, NothingBlockedChangesNothing) {
  pb::Task task;
  IkResult ik;
  Build({{"a", {{}, {}}}, {"b", {{}}}}, &task, &ik);
  ResolveBlockers(task, &ik);
  EXPECT_TRUE(ik.unreachable.empty());
  EXPECT_EQ(ik.solutions[0].grasp_size(), 2);
}

TEST(TrayBlockers, TheTrayHoldsEveryPieceAtItsFirstGraspPose) {
  StagePlan p({"a", "b"});
  ASSERT_TRUE(CheckInput(p.request, p.options, &p.input).ok());
  const auto tray = TrayPieces(p.request.task(), p.input.types, p.request.cell());
  ASSERT_EQ(tray.size(), 2u);
  EXPECT_EQ(tray[1].id(), "b");
  EXPECT_EQ(tray[1].type(), p.input.types[1]);
  for (int k = 0; k < 16; ++k)
    EXPECT_DOUBLE_EQ(tray[1].pose().m(k), p.request.task().workpieces(1).grasp_poses(0).m(k));
}

// The sequencer gets a grasp's blockers that are still to pick as its grasp_after; blockers
// already picked, and the held piece's grasp, wait for nothing.
TEST(TrayBlockers, BlockersStillOnTheTrayBecomeGraspAfter) {
  StagePlan p({"a", "b", "c"});
  p.Solve();
  std::vector<pb::WorkpieceSolution> sols;
  for (int i = 0; i < 3; ++i) sols.push_back(p.graph->Solution(i));
  ASSERT_GE(sols[0].grasp_size(), 2);
  sols[0].mutable_grasp(0)->add_blocked_by("b");
  sols[0].mutable_grasp(0)->add_blocked_by("c");
  p.graph.emplace(p.request.task(), p.input.types, std::move(sols));
  SequenceQuery q;
  q.remaining = {0, 1, 2};
  SequenceCall call = BuildSequenceRequest(p.ctx(), *p.graph, p.input, q);
  const auto& a = call.request.workpieces(0);
  const int a_grasps = a.grasp_size();  // `a` dies with the request replaced below
  ASSERT_EQ(a.grasp_after_size(), a_grasps);
  EXPECT_EQ(a.grasp_after(0).workpieces_size(), 2);
  EXPECT_EQ(a.grasp_after(1).workpieces_size(), 0);
  EXPECT_EQ(call.request.workpieces(1).grasp_after_size(), 0);
  q.remaining = {0, 2};  // b picked already
  call = BuildSequenceRequest(p.ctx(), *p.graph, p.input, q);
  ASSERT_EQ(call.request.workpieces(0).grasp_after_size(), a_grasps);
  ASSERT_EQ(call.request.workpieces(0).grasp_after(0).workpieces_size(), 1);
  EXPECT_EQ(call.request.workpieces(0).grasp_after(0).workpieces(0), "c");
  q.remaining = {0};
  call = BuildSequenceRequest(p.ctx(), *p.graph, p.input, q);
  EXPECT_EQ(call.request.workpieces(0).grasp_after_size(), 0);
}

}  // namespace
}  // namespace cellplan::gateway::plan
