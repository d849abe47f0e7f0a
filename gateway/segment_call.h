#pragma once
// One segment through the path service as a plan sees it: the reply's typed outcome read (never
// the clock or the status code), and a segment whose budget ran out planned once more with more
// budget before the move is given up.
#include <string>

#include "cellplan/v1/path.pb.h"
#include "gateway/plan_orchestrator.h"

namespace cellplan::gateway {

struct SegmentAnswer {
  // Transport or input errors only (UNAVAILABLE, INVALID_ARGUMENT, the plan's deadline): they end
  // the plan. OK whenever the path service gave an outcome.
  Status status;
  cellplan::v1::SegmentOutcome outcome = cellplan::v1::SEGMENT_OUTCOME_UNSPECIFIED;
  std::string detail;            // the path service's, when not planned
  cellplan::v1::Segment segment;  // when planned
  int attempts = 0;              // PlanSegment calls made (2 after a retry)

  bool planned() const { return status.ok() && outcome == cellplan::v1::SEGMENT_PLANNED; }
  // A verdict on this move (no path, or an end in collision): the plan forbids the move and goes on.
  bool no_path() const {
    return status.ok() && (outcome == cellplan::v1::SEGMENT_NO_PATH_IN_BUDGET ||
                           outcome == cellplan::v1::SEGMENT_DISCONNECTED ||
                           outcome == cellplan::v1::SEGMENT_START_OR_GOAL_INVALID);
  }
};

// The path service's budget when a request leaves it 0 (PathOptions.time_budget_ms).
inline constexpr double kPathDefaultBudgetMs = 2000;

// Calls backends.PlanSegment; a SEGMENT_NO_PATH_IN_BUDGET answer is asked once more with
// `retry_budget_factor` times the budget (0: no retry), if the plan's deadline has not passed.
// An answer without an outcome (an old or broken path service) is INTERNAL.
SegmentAnswer PlanSegmentWithRetry(Backends& backends, cellplan::v1::PlanSegmentRequest request,
                                   Clock::time_point deadline, double retry_budget_factor);

}  // namespace cellplan::gateway
