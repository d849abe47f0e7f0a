#include "gateway/plan/ik_stage.h"

#include <gtest/gtest.h>

#include <set>

#include "stage_fixture.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

TEST(IkStage, GlobalFieldNamesTheTasksWorkpiece) {
  EXPECT_EQ(GlobalField("workpieces[1].grasp_poses[2]", {4, 7}), "task.workpieces[7].grasp_poses[2]");
  EXPECT_EQ(GlobalField("workpieces[0]", {3}), "task.workpieces[3]");
  EXPECT_EQ(GlobalField("workpieces[5].id", {3}), "workpieces[5].id");  // not in the batch
  EXPECT_EQ(GlobalField("workpieces[x].id", {3}), "workpieces[x].id");
  EXPECT_EQ(GlobalField("robot.v_max[2]", {3}), "robot.v_max[2]");
}

TEST(IkStage, BatchesAllWorkpiecesAndHandsEachOnOnce) {
  OrchestratorOptions o;
  o.ik_batch = 2;
  StagePlan p({"a", "bad1", "c", "d", "e"}, o);
  ASSERT_TRUE(CheckInput(p.request, p.options, &p.input).ok());
  std::multiset<std::string> handed;
  IkResult ik;
  const PlanContext ctx = p.ctx();
  ASSERT_TRUE(SolveIk(ctx, p.input, [&](const pb::WorkpieceSolution& s) { handed.insert(s.id()); },
                      &ik).ok());
  EXPECT_EQ(p.backends.ik_calls.load(), 3);  // 2 + 2 + 1
  EXPECT_EQ(handed, (std::multiset<std::string>{"a", "bad1", "c", "d", "e"}));
  ASSERT_EQ(ik.solutions.size(), 5u);
  EXPECT_EQ(ik.solutions[3].id(), "d");  // in task order, whatever the completion order
  EXPECT_EQ(ik.feasible, (std::vector<bool>{true, false, true, true, true}));
  ASSERT_EQ(ik.unreachable.size(), 1u);
  EXPECT_EQ(ik.unreachable[0].first, 1);
  EXPECT_EQ(ik.unreachable[0].second, "no grasp configuration: out of reach");
}

TEST(IkStage, CandidatesArePrunedBeforeTheyAreHandedOn) {
  OrchestratorOptions o;
  o.max_candidates = 3;
  StagePlan p({"a"}, o);
  p.backends.extra_candidates = 10;
  ASSERT_TRUE(CheckInput(p.request, p.options, &p.input).ok());
  int grasps_handed = 0;
  IkResult ik;
  ASSERT_TRUE(SolveIk(p.ctx(), p.input, [&](const pb::WorkpieceSolution& s) {
    grasps_handed = s.grasp_size();
  }, &ik).ok());
  EXPECT_EQ(grasps_handed, 3);
  EXPECT_EQ(ik.solutions[0].grasp_size(), 3);
  EXPECT_EQ(ik.solutions[0].putaway_size(), 2);
}

TEST(IkStage, AnErrorNamesTheTasksFieldAndEndsTheStage) {
  OrchestratorOptions o;
  o.ik_batch = 2;
  StagePlan p({"a", "b", "c"}, o);
  p.backends.ik_error = [](const pb::WorkpieceRequest& w) {
    return w.id() == "b" ? InvalidArgument("workpieces[1].putaway_poses[0]", "not rigid")
                         : Status::Ok();
  };
  ASSERT_TRUE(CheckInput(p.request, p.options, &p.input).ok());
  IkResult ik;
  const Status s = SolveIk(p.ctx(), p.input, [](const pb::WorkpieceSolution&) {}, &ik);
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(s.field, "task.workpieces[1].putaway_poses[0]");
  EXPECT_EQ(s.message, "ik: not rigid");
}

}  // namespace
}  // namespace cellplan::gateway::plan
