#include "common/limits/budget_check.h"

#include <cmath>
#include <cstdio>

namespace cellplan::limits {
namespace {

std::string Number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

Status CheckBudgetMs(double value_ms, const std::string& field, double max_ms) {
  const std::string rule = "must be a finite number of milliseconds in [0, " + Number(max_ms) +
                           "] (0 = the default)";
  if (std::isnan(value_ms)) return InvalidArgument(field, "is NaN; " + rule);
  if (std::isinf(value_ms)) return InvalidArgument(field, "is infinite; " + rule);
  if (value_ms < 0) return InvalidArgument(field, "is negative (" + Number(value_ms) + "); " + rule);
  if (value_ms > max_ms) {
    return InvalidArgument(field, Number(value_ms) + " ms is above the maximum of " + Number(max_ms) +
                                      " ms; " + rule);
  }
  return Status::Ok();
}

double BudgetMsOrDefault(double value_ms, double default_ms, const std::string& field, double max_ms) {
  const Status s = CheckBudgetMs(value_ms, field, max_ms);
  if (!s.ok()) throw StatusError(s);
  return value_ms > 0 ? value_ms : default_ms;
}

}  // namespace cellplan::limits
