// The gateway's request-wide checks: budgets by the one rule, caps as RESOURCE_EXHAUSTED.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gateway/request_limits.h"

namespace cellplan::gateway {
namespace {

cellplan::v1::PlanRequest Task(int workpieces, int poses, uint32_t symmetry) {
  cellplan::v1::PlanRequest r;
  for (int i = 0; i < workpieces; ++i) {
    auto* w = r.mutable_task()->add_workpieces();
    w->set_id("w" + std::to_string(i));
    w->set_symmetry(symmetry);
    for (int k = 0; k < poses; ++k) {
      w->add_grasp_poses();
      w->add_putaway_poses();
    }
  }
  return r;
}

TEST(RequestLimits, AGoodRequestPasses) {
  EXPECT_TRUE(CheckPlanRequestLimits(Task(200, 2, 4), {}).ok());
  auto r = Task(3, 1, 1);
  r.mutable_options()->set_segment_budget_ms(600000);
  r.mutable_options()->set_max_resequence_rounds(20);
  EXPECT_TRUE(CheckPlanRequestLimits(r, {}).ok());
}

TEST(RequestLimits, BadBudgetsAreInvalidArgument) {
  for (double v : {std::nan(""), std::numeric_limits<double>::infinity(), -1.0, 1e300}) {
    auto r = Task(1, 1, 1);
    r.mutable_options()->set_segment_budget_ms(v);
    Status s = CheckPlanRequestLimits(r, {});
    EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
    EXPECT_EQ(s.field, "options.segment_budget_ms");
    r = Task(1, 1, 1);
    r.mutable_options()->set_sequencing_budget_ms(v);
    s = CheckPlanRequestLimits(r, {});
    EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
    EXPECT_EQ(s.field, "options.sequencing_budget_ms");
    EXPECT_NE(s.message.find("600000"), std::string::npos);
  }
}

TEST(RequestLimits, CapsAreResourceExhaustedNamingTheField) {
  struct Case {
    cellplan::v1::PlanRequest request;
    std::string field, words;
  };
  auto rounds = Task(1, 1, 1);
  rounds.mutable_options()->set_max_resequence_rounds(21);
  auto prec = Task(2, 1, 1);
  for (int i = 0; i < 10001; ++i) prec.mutable_task()->add_precedence();
  std::vector<Case> cases = {
      {Task(201, 1, 1), "task.workpieces", "201 workpieces; at most 200"},
      {Task(1, 1001, 1), "task.workpieces[0].grasp_poses", "at most 1000"},
      {Task(1, 1, 361), "task.workpieces[0].symmetry", "at most 360"},
      {Task(1, 200, 360), "task.workpieces", "144000 pose steps"},
      {rounds, "options.max_resequence_rounds", "at most 20"},
      {prec, "task.precedence", "at most 10000"},
  };
  for (const Case& c : cases) {
    const Status s = CheckPlanRequestLimits(c.request, {});
    EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << c.field;
    EXPECT_EQ(s.field, c.field);
    EXPECT_NE(s.message.find(c.words), std::string::npos) << s.message;
  }
  EXPECT_TRUE(CheckPlanRequestLimits(Task(201, 1, 1), {.max_workpieces = 300}).ok());
}

}  // namespace
}  // namespace cellplan::gateway
