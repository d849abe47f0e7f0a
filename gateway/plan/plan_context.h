#pragma once
// What every stage of one plan shares and never changes: the request, the options, the services
// and the deadline. Read-only, so any thread of the plan may read it.
#include <chrono>

#include "gateway/plan_orchestrator.h"

namespace cellplan::gateway::plan {

struct PlanContext {
  const cellplan::v1::PlanRequest& request;
  const OrchestratorOptions& options;
  Backends& backends;  // thread-safe (see Backends)
  Clock::time_point deadline;
};

inline double MsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// A service error that ends the plan, as opposed to one move the path planner could not find.
bool IsFatal(const Status& s, Clock::time_point deadline);

inline Status SegmentDeadlinePassed() {
  return {StatusCode::kDeadlineExceeded, "the plan's deadline passed while planning segments", ""};
}

}  // namespace cellplan::gateway::plan
