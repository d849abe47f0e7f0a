#include "gateway/segment_call.h"

#include <utility>

namespace cellplan::gateway {

namespace pb = cellplan::v1;

SegmentAnswer PlanSegmentWithRetry(Backends& backends, pb::PlanSegmentRequest request,
                                   Clock::time_point deadline, double retry_budget_factor) {
  SegmentAnswer a;
  for (;;) {
    pb::PlanSegmentResponse response;
    ++a.attempts;
    a.status = backends.PlanSegment(request, &response, deadline);
    if (!a.status.ok()) return a;
    a.outcome = response.outcome();
    a.detail = response.detail();
    if (a.outcome == pb::SEGMENT_PLANNED) {
      a.segment = std::move(*response.mutable_segment());
      return a;
    }
    if (!a.no_path()) {
      a.status = {StatusCode::kInternal,
                  "path: the answer for segment " + std::to_string(request.segment().index()) +
                      " carries no outcome (" + pb::SegmentOutcome_Name(a.outcome) + ")",
                  ""};
      return a;
    }
    const bool retry = a.outcome == pb::SEGMENT_NO_PATH_IN_BUDGET && a.attempts == 1 &&
                       retry_budget_factor > 0 && Clock::now() < deadline;
    if (!retry) return a;
    const double first = request.options().time_budget_ms() > 0 ? request.options().time_budget_ms()
                                                                 : kPathDefaultBudgetMs;
    request.mutable_options()->set_time_budget_ms(first * retry_budget_factor);
  }
}

}  // namespace cellplan::gateway
