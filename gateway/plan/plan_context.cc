#include "gateway/plan/plan_context.h"

namespace cellplan::gateway::plan {

bool IsFatal(const Status& s, Clock::time_point deadline) {
  if (Clock::now() >= deadline) return true;
  switch (s.code) {
    case StatusCode::kFailedPrecondition:  // every order is forbidden
    case StatusCode::kAborted:
    case StatusCode::kOutOfRange:
      return false;
    default:
      return true;
  }
}

}  // namespace cellplan::gateway::plan
