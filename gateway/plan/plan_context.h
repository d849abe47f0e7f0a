#pragma once
// What every stage of one plan shares and never changes: the request, the options, the services,
// the deadline and the scene its IK and path requests name. Read-only, so any thread of the plan
// may read it.
#include <chrono>

#include "gateway/plan_orchestrator.h"
#include "gateway/plan_scene.h"

namespace cellplan::gateway::plan {

struct PlanContext {
  const cellplan::v1::PlanRequest& request;
  const OrchestratorOptions& options;
  Backends& backends;  // thread-safe (see Backends)
  Clock::time_point deadline;
  const PlanScene& scene;  // fills the robot and cell (or their hash) into service requests
};

inline double MsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// A sequencing error that ends the plan, as opposed to "no order satisfies the rules". (A failed
// segment's verdict is typed: IsFatal(const SegmentResult&, ...) in segment_dispatcher.h.)
bool IsFatal(const Status& s, Clock::time_point deadline);

inline Status SegmentDeadlinePassed() {
  return {StatusCode::kDeadlineExceeded, "the plan's deadline passed while planning segments", ""};
}

}  // namespace cellplan::gateway::plan
