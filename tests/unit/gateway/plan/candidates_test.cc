#include "gateway/plan/candidates.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/kinematics/robot_model.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

pb::IkCandidate Cand(double q0, double q1, uint32_t branch) {
  pb::IkCandidate c;
  for (double v : {q0, q1, 0.0, 0.0, 0.0, 0.0}) c.mutable_config()->add_q(v);
  c.set_branch(branch);
  return c;
}

kinematics::RobotModel Robot() {
  kinematics::RobotModel r;
  r.v_max = kinematics::Joints::Constant(1.0);
  r.a_max = kinematics::Joints::Constant(1.0);
  return r;
}

TEST(Candidates, TimeFromStartIsTheSlowestJointsTrapezoid) {
  const kinematics::Joints start = kinematics::Joints::Zero();
  // 2 rad at v = a = 1: 2/1 + 1/1 = 3 s; the other joint moves less.
  EXPECT_DOUBLE_EQ(TimeFromStart(Cand(2.0, 0.5, 0).config(), start, Robot()), 3.0);
  pb::JointConfig short_config;  // missing joints read as 0
  short_config.add_q(2.0);
  EXPECT_DOUBLE_EQ(TimeFromStart(short_config, start, Robot()), 3.0);
}

TEST(Candidates, SameTurnIsWithinHalfATurnOfTheStartWithTiesToThePrincipalValue) {
  const kinematics::Joints start = kinematics::Joints::Zero();
  EXPECT_TRUE(SameTurnAsStart(Cand(7.0, 3.0, 0).config(), start));  // the base turns freely
  EXPECT_FALSE(SameTurnAsStart(Cand(0.0, 3.3, 0).config(), start));
  EXPECT_TRUE(SameTurnAsStart(Cand(0.0, M_PI, 0).config(), start));    // tie: principal value
  EXPECT_FALSE(SameTurnAsStart(Cand(0.0, -M_PI, 0).config(), start));  // tie: not principal
}

TEST(Candidates, PruneKeepsTheBestOfEveryBranchThenTheNearestInTheirOrder) {
  google::protobuf::RepeatedPtrField<pb::IkCandidate> cands;
  *cands.Add() = Cand(0.5, 0, 1);  // 0: branch 1, 1.5 s
  *cands.Add() = Cand(0.1, 0, 1);  // 1: branch 1, nearest
  *cands.Add() = Cand(0.9, 0, 2);  // 2: branch 2, its best
  *cands.Add() = Cand(0.2, 0, 1);  // 3: branch 1, second nearest
  *cands.Add() = Cand(1.5, 0, 2);  // 4: branch 2, far
  PruneCandidates(&cands, kinematics::Joints::Zero(), Robot(), {3, false});
  ASSERT_EQ(cands.size(), 3);
  EXPECT_DOUBLE_EQ(cands[0].config().q(0), 0.1);
  EXPECT_DOUBLE_EQ(cands[1].config().q(0), 0.9);
  EXPECT_DOUBLE_EQ(cands[2].config().q(0), 0.2);
}

// Issue #15: a free grasp is never pruned for a nearer one that waits for a neighbour.
TEST(Candidates, PruneKeepsFreeGraspsBeforeBlockedOnes) {
  google::protobuf::RepeatedPtrField<pb::IkCandidate> cands;
  *cands.Add() = Cand(0.1, 0, 1);  // 0: branch 1, nearest, blocked
  *cands.Add() = Cand(0.2, 0, 1);  // 1: branch 1, blocked
  *cands.Add() = Cand(0.9, 0, 1);  // 2: branch 1, far, free
  *cands.Add() = Cand(0.3, 0, 2);  // 3: branch 2, blocked
  *cands.Add() = Cand(1.2, 0, 2);  // 4: branch 2, free
  for (int k : {0, 1, 3}) cands[k].add_blocked_by("wp9");
  PruneCandidates(&cands, kinematics::Joints::Zero(), Robot(), {3, false});
  ASSERT_EQ(cands.size(), 3);
  EXPECT_DOUBLE_EQ(cands[0].config().q(0), 0.1);  // the nearest blocked one fills the last place
  EXPECT_DOUBLE_EQ(cands[1].config().q(0), 0.9);
  EXPECT_DOUBLE_EQ(cands[2].config().q(0), 1.2);
  EXPECT_EQ(cands[1].blocked_by_size() + cands[2].blocked_by_size(), 0);
}

TEST(Candidates, PruneKeepsEveryCandidateWhenNoneIsOfTheStartsTurnOrThereIsNoLimit) {
  google::protobuf::RepeatedPtrField<pb::IkCandidate> cands;
  *cands.Add() = Cand(0, 4.0, 0);
  *cands.Add() = Cand(0, -4.0, 1);
  PruneCandidates(&cands, kinematics::Joints::Zero(), Robot(), {0, true});
  EXPECT_EQ(cands.size(), 2);
  *cands.Add() = Cand(0, 0.5, 2);  // now one is of the start's turn
  PruneCandidates(&cands, kinematics::Joints::Zero(), Robot(), {0, true});
  ASSERT_EQ(cands.size(), 1);
  EXPECT_EQ(cands[0].branch(), 2u);
}

}  // namespace
}  // namespace cellplan::gateway::plan
