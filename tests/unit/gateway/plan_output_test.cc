#include "gateway/client/plan_output.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>

#include "common/status/status.h"

namespace cellplan::client {
namespace {

using cellplan::v1::PlanEvent;

// start -> grasp:a -> putaway:a -> end, each segment a rest-to-rest move of joint 0 by 0.5 rad.
CollectedPlan SamplePlan() {
  CollectedPlan plan;
  PlanEvent e;
  e.mutable_accepted()->set_workpieces(1);
  plan.Add(e);
  const char* names[4] = {"start", "grasp:a", "putaway:a", "end"};
  double t = 0;
  for (int k = 0; k < 3; ++k) {
    PlanEvent ev;
    auto* s = ev.mutable_segment();
    s->set_index(k);
    s->set_count(3);
    s->set_from(names[k]);
    s->set_to(names[k + 1]);
    if (k == 1) s->set_holding("a");
    s->mutable_segment()->set_planner("direct");
    s->mutable_segment()->set_duration_s(1.0);
    for (int i = 0; i <= 4; ++i) {
      auto* p = s->mutable_segment()->add_points();
      double u = i / 4.0;
      p->set_t(t + u);
      double dir = k == 1 ? -1 : 1;
      double q0 = (k == 1 ? 0.5 : 0.0) + dir * 0.5 * (3 * u * u - 2 * u * u * u);
      p->add_q(q0);
      p->add_qd(dir * 0.5 * (6 * u - 6 * u * u));
      for (int j = 1; j < 6; ++j) {
        p->add_q(0);
        p->add_qd(0);
      }
    }
    t += 1.0 + (k == 0 ? 0.25 : 0);  // 0.25 s grasp dwell
    plan.Add(ev);
  }
  PlanEvent sum;
  auto* s = sum.mutable_summary();
  s->set_status(cellplan::v1::PLAN_PARTIAL);
  s->add_order("a");
  s->set_motion_time_s(3.25);
  s->set_sequence_motion_time_s(2.5);
  auto* u = s->add_unreachable();
  u->set_workpiece("b");
  u->set_reason("no grasp configuration: out of reach");
  auto* pick = s->add_picks();
  pick->set_workpiece("a");
  for (int i = 0; i < 16; ++i) pick->mutable_grasp_pose()->add_m(i % 5 == 0 ? 1 : 0);
  for (int i = 0; i < 16; ++i) pick->mutable_putaway_pose()->add_m(i % 5 == 0 ? 1 : 0);
  for (int i = 0; i < 6; ++i) pick->mutable_grasp_config()->add_q(i == 0 ? 0.5 : 0);
  for (int i = 0; i < 6; ++i) pick->mutable_putaway_config()->add_q(0);
  s->mutable_timing()->set_first_segment_ms(12);
  s->set_solver("exact-dp");
  s->set_proven_optimal(true);
  plan.Add(sum);
  return plan;
}

TEST(PlanJson, HasEveryFieldOfTheFormat) {
  RobotInfo robot{"ur5", {"j1", "j2", "j3", "j4", "j5", "j6"}, std::vector<double>(6, 3.14),
                  std::vector<double>(6, 3.14), 0.15, std::vector<double>(16, 0)};
  auto j = nlohmann::json::parse(PlanJsonText(SamplePlan(), robot));
  EXPECT_EQ(j["format"], "cellplan.plan/2");
  EXPECT_EQ(j["status"], "PARTIAL");
  for (const char* k : {"model", "joint_names", "v_max", "a_max", "tcp_offset_z", "base_pose"})
    EXPECT_TRUE(j["robot"].contains(k)) << k;
  EXPECT_EQ(j["order"], nlohmann::json::array({"a"}));
  ASSERT_EQ(j["picks"].size(), 1u);
  EXPECT_EQ(j["picks"][0]["grasp_pose"].size(), 16u);
  EXPECT_EQ(j["picks"][0]["grasp_config"].size(), 6u);
  ASSERT_EQ(j["segments"].size(), 3u);
  EXPECT_TRUE(j["segments"][0]["holding"].is_null());
  EXPECT_EQ(j["segments"][1]["holding"], "a");
  EXPECT_EQ(j["segments"][1]["from"], "grasp:a");
  EXPECT_EQ(j["segments"][2]["to"], "end");
  EXPECT_EQ(j["segments"][0]["points"][0].size(), 3u);  // t, q, qd
  EXPECT_DOUBLE_EQ(j["segments"][2]["points"][0]["t"], 2.25);
  EXPECT_DOUBLE_EQ(j["motion_time_s"], 3.25);
  EXPECT_DOUBLE_EQ(j["sequence_motion_time_s"], 2.5);
  EXPECT_EQ(j["unreachable"][0]["workpiece"], "b");
  for (const char* k : {"ik", "sequencing", "path_planning", "first_segment", "total"})
    EXPECT_TRUE(j["timing_ms"].contains(k)) << k;
  EXPECT_EQ(j["sequencing"]["solver"], "exact-dp");
  EXPECT_EQ(j["sequencing"]["proven_optimal"], true);
}

TEST(PlanCollect, RejectsOutOfOrderSegments) {
  CollectedPlan plan;
  PlanEvent e;
  e.mutable_segment()->set_index(1);
  EXPECT_THROW(plan.Add(e), StatusError);
}

// start -> grasp:a, then a put-back (grasp:a -> grasp:a holding a), then grasp:a -> end: the
// gripper closes on arrival at a's grasp and opens again after the put-back.
TEST(UrScript, PutBackOpensTheGripper) {
  CollectedPlan plan;
  PlanEvent e;
  e.mutable_accepted()->set_workpieces(1);
  plan.Add(e);
  const char* from[3] = {"start", "grasp:a", "grasp:a"};
  const char* to[3] = {"grasp:a", "grasp:a", "end"};
  for (int k = 0; k < 3; ++k) {
    PlanEvent ev;
    auto* s = ev.mutable_segment();
    s->set_index(k);
    s->set_count(3);
    s->set_from(from[k]);
    s->set_to(to[k]);
    if (k == 1) s->set_holding("a");
    s->mutable_segment()->set_planner(k == 1 ? "put-back" : "direct");
    s->mutable_segment()->set_duration_s(1.0);
    for (int i = 0; i <= 1; ++i) {
      auto* p = s->mutable_segment()->add_points();
      p->set_t(k + i);
      for (int j = 0; j < 6; ++j) {
        p->add_q(k == 0 && i == 0 ? 0.0 : (k == 2 && i == 1 ? 0.0 : 0.5 * (j == 0)));
        p->add_qd(0);
      }
    }
    plan.Add(ev);
  }
  std::string s = PlanToUrScript(plan);
  const auto seg1 = s.find("# segment 1: grasp:a -> grasp:a holding a (put-back");
  const auto seg2 = s.find("# segment 2:");
  ASSERT_NE(seg1, std::string::npos);
  ASSERT_NE(seg2, std::string::npos);
  const auto close = s.find("  cellplan_gripper_close()\n");
  EXPECT_LT(close, seg1);
  const auto open = s.find("  cellplan_gripper_open()\n", seg1);
  EXPECT_LT(open, seg2);
  EXPECT_EQ(s.find("  cellplan_gripper_close()\n", seg1), std::string::npos);
}

TEST(UrScript, HooksDwellAndTiming) {
  std::string s = PlanToUrScript(SamplePlan());
  EXPECT_NE(s.find("def cellplan_gripper_close():"), std::string::npos);
  EXPECT_NE(s.find("def cellplan_gripper_open():"), std::string::npos);
  EXPECT_NE(s.find("HOOK"), std::string::npos);
  EXPECT_NE(s.find("movej([0.000000, 0.000000"), std::string::npos);
  // close after segment 0 (at the grasp), then the 0.25 s dwell; open after segment 1.
  auto close = s.find("  cellplan_gripper_close()\n");
  auto dwell = s.find("  sleep(0.250000)\n");
  auto seg1 = s.find("# segment 1: grasp:a -> putaway:a holding a");
  auto seg2 = s.find("# segment 2:");
  auto open = s.rfind("  cellplan_gripper_open()\n");
  ASSERT_NE(close, std::string::npos);
  ASSERT_NE(dwell, std::string::npos);
  ASSERT_NE(seg1, std::string::npos);
  EXPECT_LT(close, dwell);
  EXPECT_LT(dwell, seg1);
  EXPECT_LT(seg1, open);
  EXPECT_LT(open, seg2);
  // 1 s per segment at 8 ms: 125 servoj commands + the settling ones, per segment.
  std::regex servo("servoj\\(");
  auto n = std::distance(std::sregex_iterator(s.begin(), s.end(), servo), std::sregex_iterator());
  EXPECT_EQ(n, 3 * (125 + 13));
  // Hermite resampling of the smoothstep reaches the target: the last servoj of segment 0 is 0.5.
  auto last0 = s.rfind("servoj([0.500000", seg1);
  EXPECT_NE(last0, std::string::npos);
  EXPECT_NE(s.find("cellplan_program()\n", s.size() - 30), std::string::npos);
}

}  // namespace
}  // namespace cellplan::client
