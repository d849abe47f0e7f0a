#pragma once
// The one rule for every time budget a request carries (path, sequencing, gateway): 0 means "the
// service's default"; NaN, +-inf, a negative value or one above the documented maximum is
// INVALID_ARGUMENT naming the field and the maximum. Nothing is clamped silently.
#include <string>

#include "common/status/status.h"

namespace cellplan::limits {

// Largest time budget any request may carry, per field; documented in proto/cellplan/v1/*.proto.
inline constexpr double kMaxBudgetMs = 600000;  // 10 minutes

// Returns INVALID_ARGUMENT (field named, maximum stated) or OK.
Status CheckBudgetMs(double value_ms, const std::string& field, double max_ms = kMaxBudgetMs);

// The budget to use: `default_ms` for 0, the value itself when valid; throws StatusError otherwise.
double BudgetMsOrDefault(double value_ms, double default_ms, const std::string& field,
                         double max_ms = kMaxBudgetMs);

}  // namespace cellplan::limits
