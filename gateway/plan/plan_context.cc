#include "gateway/plan/plan_context.h"

namespace cellplan::gateway::plan {

bool IsFatal(const Status& s, Clock::time_point deadline) {
  if (Clock::now() >= deadline) return true;
  switch (s.code) {
    case StatusCode::kDeadlineExceeded:    // the path service's "no path within the budget"
    case StatusCode::kFailedPrecondition:  // e.g. an end configuration in collision
    case StatusCode::kNotFound:
    case StatusCode::kAborted:
    case StatusCode::kOutOfRange:
      return false;
    default:
      return true;
  }
}

}  // namespace cellplan::gateway::plan
