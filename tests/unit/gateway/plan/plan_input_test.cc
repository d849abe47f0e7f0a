#include "gateway/plan/plan_input.h"

#include <gtest/gtest.h>

#include "tests/support/fake_backends.h"

namespace cellplan::gateway::plan {
namespace {

Status Check(const cellplan::v1::PlanRequest& r, OrchestratorOptions o = {}) {
  PlanInput in;
  return CheckInput(r, o, &in);
}

TEST(PlanInput, KeepsTheIndexAndTheHeldTypes) {
  auto r = fake::Request({"a", "b"});
  r.mutable_task()->mutable_workpieces(1)->set_type("tray");
  PlanInput in;
  ASSERT_TRUE(CheckInput(r, {}, &in).ok());
  EXPECT_EQ(in.index.at("b"), 1);
  EXPECT_EQ(in.types, (std::vector<std::string>{"box", "tray"}));  // the cell's first by default
  EXPECT_DOUBLE_EQ(in.end[0], 0.05);
}

TEST(PlanInput, ErrorsNameTheField) {
  auto r = fake::Request({"a", "a"});
  EXPECT_EQ(Check(r).field, "task.workpieces[1].id");
  r = fake::Request({"a"});
  r.mutable_task()->mutable_workpieces(0)->clear_putaway_poses();
  EXPECT_EQ(Check(r).field, "task.workpieces[0].putaway_poses");
  r = fake::Request({"a"});
  auto* p = r.mutable_task()->add_precedence();
  p->set_before("a");
  p->set_after("zz");
  EXPECT_EQ(Check(r).field, "task.precedence[0].after");
  r = fake::Request({"a"});
  r.mutable_task()->set_putaway_dwell_s(-1);
  EXPECT_EQ(Check(r).field, "task.grasp_dwell_s");
  r = fake::Request({"a"});
  r.mutable_task()->mutable_start()->add_q(0);
  EXPECT_EQ(Check(r).field, "task.start");
  OrchestratorOptions small;
  small.max_workpieces = 1;
  EXPECT_EQ(Check(fake::Request({"a", "b"}), small).field, "task.workpieces");
}

}  // namespace
}  // namespace cellplan::gateway::plan
