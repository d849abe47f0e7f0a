// The one budget rule: 0 = default, NaN / inf / negative / above the maximum = INVALID_ARGUMENT.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/limits/budget_check.h"

namespace cellplan::limits {
namespace {

TEST(BudgetCheck, ValidValuesPassAndZeroIsTheDefault) {
  EXPECT_TRUE(CheckBudgetMs(0, "b").ok());
  EXPECT_TRUE(CheckBudgetMs(1e-3, "b").ok());
  EXPECT_TRUE(CheckBudgetMs(kMaxBudgetMs, "b").ok());
  EXPECT_EQ(BudgetMsOrDefault(0, 25, "b"), 25);
  EXPECT_EQ(BudgetMsOrDefault(40, 25, "b"), 40);
}

TEST(BudgetCheck, EveryBadValueNamesTheFieldAndTheMaximum) {
  const double inf = std::numeric_limits<double>::infinity();
  for (double v : {std::nan(""), inf, -inf, -1.0, -1e-300, 1e300, kMaxBudgetMs + 1}) {
    SCOPED_TRACE(v);
    const Status s = CheckBudgetMs(v, "options.segment_budget_ms");
    EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
    EXPECT_EQ(s.field, "options.segment_budget_ms");
    EXPECT_NE(s.message.find("600000"), std::string::npos) << s.message;
    try {
      BudgetMsOrDefault(v, 25, "x");
      ADD_FAILURE() << "no throw";
    } catch (const StatusError& e) {
      EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
      EXPECT_EQ(e.status().field, "x");
    }
  }
  EXPECT_NE(CheckBudgetMs(std::nan(""), "f").message.find("NaN"), std::string::npos);
  EXPECT_NE(CheckBudgetMs(-2, "f").message.find("negative"), std::string::npos);
  EXPECT_NE(CheckBudgetMs(1e300, "f").message.find("above the maximum"), std::string::npos);
  EXPECT_FALSE(CheckBudgetMs(50, "f", 10).ok());  // a tighter maximum of a caller
}

}  // namespace
}  // namespace cellplan::limits
