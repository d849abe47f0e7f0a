// plan.json format 2 and the URScript program with linear moves (issue #15): kinds, the Cartesian
// path of linear segments, the gripper at the grasp pose (before the retreat), and the movel
// variant that says its timing differs.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "gateway/client/plan_output.h"

namespace cellplan::client {
namespace {

using cellplan::v1::PlanEvent;
namespace pb = cellplan::v1;

// start -> (transfer) grasp:a, grasp_approach, grasp_retreat, (transfer) putaway:a, put_approach,
// put_retreat, (transfer) end; each a 0.1 s move of joint 0.
CollectedPlan LinearPlan() {
  CollectedPlan plan;
  struct S {
    pb::SegmentKind kind;
    const char *from, *to, *holding;
  };
  const S segs[] = {{pb::SEGMENT_KIND_TRANSFER, "start", "grasp:a", ""},
                    {pb::SEGMENT_KIND_GRASP_APPROACH, "grasp:a", "grasp:a", ""},
                    {pb::SEGMENT_KIND_GRASP_RETREAT, "grasp:a", "grasp:a", "a"},
                    {pb::SEGMENT_KIND_TRANSFER, "grasp:a", "putaway:a", "a"},
                    {pb::SEGMENT_KIND_PUT_APPROACH, "putaway:a", "putaway:a", "a"},
                    {pb::SEGMENT_KIND_PUT_RETREAT, "putaway:a", "putaway:a", ""},
                    {pb::SEGMENT_KIND_TRANSFER, "putaway:a", "end", ""}};
  double t = 0, q = 0;
  for (int k = 0; k < 7; ++k) {
    PlanEvent ev;
    auto* s = ev.mutable_segment();
    s->set_index(k);
    s->set_count(7);
    s->set_kind(segs[k].kind);
    s->set_from(segs[k].from);
    s->set_to(segs[k].to);
    s->set_holding(segs[k].holding);
    s->mutable_segment()->set_planner(segs[k].kind == pb::SEGMENT_KIND_TRANSFER ? "direct" : "linear");
    s->mutable_segment()->set_duration_s(0.1);
    for (int i = 0; i <= 2; ++i) {
      auto* p = s->mutable_segment()->add_points();
      p->set_t(t + 0.05 * i);
      p->add_q(q + 0.01 * i);
      for (int j = 1; j < 6; ++j) p->add_q(0);
      if (segs[k].kind != pb::SEGMENT_KIND_TRANSFER) {
        auto* pose = s->mutable_segment()->add_tcp_path();
        for (int m = 0; m < 16; ++m) pose->add_m(m % 5 == 0 ? 1 : (m == 11 ? 0.01 * i : 0));
      }
    }
    t += 0.1;
    q += 0.02;
    plan.Add(ev);
  }
  PlanEvent sum;
  sum.mutable_summary()->set_status(pb::PLAN_OK);
  sum.mutable_summary()->add_order("a");
  sum.mutable_summary()->set_motion_time_s(0.7);
  sum.mutable_summary()->set_linear_motion_s(0.4);
  plan.Add(sum);
  return plan;
}

TEST(PlanJsonLinear, EverySegmentHasAKindAndLinearOnesTheirCartesianPath) {
  RobotInfo robot{"ur5", {"j1", "j2", "j3", "j4", "j5", "j6"}, std::vector<double>(6, 3.14),
                  std::vector<double>(6, 3.14), 0.15, std::vector<double>(16, 0)};
  const auto j = nlohmann::json::parse(PlanJsonText(LinearPlan(), robot));
  EXPECT_EQ(j["format"], "cellplan.plan/2");
  EXPECT_DOUBLE_EQ(j["linear_motion_s"].get<double>(), 0.4);
  const char* kinds[] = {"transfer",     "grasp_approach", "grasp_retreat", "transfer",
                         "put_approach", "put_retreat",    "transfer"};
  ASSERT_EQ(j["segments"].size(), 7u);
  for (int k = 0; k < 7; ++k) {
    const auto& s = j["segments"][k];
    EXPECT_EQ(s["kind"], kinds[k]);
    if (s["kind"] == "transfer") {
      EXPECT_FALSE(s.contains("tcp_path"));
    } else {
      ASSERT_EQ(s["tcp_path"].size(), s["points"].size());
      EXPECT_EQ(s["tcp_path"][2].size(), 16u);
      EXPECT_DOUBLE_EQ(s["tcp_path"][2][11].get<double>(), 0.02);
    }
  }
}

TEST(UrScriptLinear, GripperActsAtTheGraspPoseAndLinesAreServojByDefault) {
  const std::string script = PlanToUrScript(LinearPlan());
  // close after the approach, before the retreat; open after the put approach.
  const size_t approach = script.find("grasp_approach: grasp:a");
  const size_t close = script.find("cellplan_gripper_close()\n", script.find("end\n", script.find("def cellplan_gripper_open")));
  const size_t retreat = script.find("grasp_retreat: grasp:a");
  ASSERT_NE(approach, std::string::npos);
  ASSERT_NE(retreat, std::string::npos);
  EXPECT_LT(approach, close);
  EXPECT_LT(close, retreat);
  const size_t put_retreat = script.find("put_retreat: putaway:a");
  const size_t open = script.rfind("cellplan_gripper_open()\n", put_retreat);
  EXPECT_GT(open, script.find("put_approach: putaway:a"));
  EXPECT_EQ(script.find("movel("), std::string::npos);
  EXPECT_EQ(script.find("DIFFERS"), std::string::npos);
}

TEST(UrScriptLinear, MovelVariantSaysItsTimingDiffers) {
  UrScriptOptions o;
  o.movel = true;
  const std::string script = PlanToUrScript(LinearPlan(), o);
  EXPECT_NE(script.find("timing DIFFERS"), std::string::npos);
  size_t n = 0;
  for (size_t at = script.find("movel(get_forward_kin("); at != std::string::npos;
       at = script.find("movel(get_forward_kin(", at + 1))
    ++n;
  EXPECT_EQ(n, 4u);  // one per linear move
}

}  // namespace
}  // namespace cellplan::client
