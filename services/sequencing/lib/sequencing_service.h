#pragma once
// The Sequence method, socket-free: proto request -> problem + options -> solve -> proto reply.
#include <chrono>

#include "cellplan/v1/sequencing.pb.h"
#include "common/limits/memory_budget.h"
#include "common/status/status.h"
#include "services/sequencing/lib/sequencing_problem.h"
#include "services/sequencing/lib/solve_options.h"

namespace cellplan::sequencing {

inline constexpr double kDefaultTimeBudgetMs = 2000;

// Field paths follow the proto ("workpieces[2].grasp[0]"). Throws StatusError(INVALID_ARGUMENT)
// for a time_budget_ms that is NaN, infinite, negative or above limits::kMaxBudgetMs, or unknown
// enum values; RESOURCE_EXHAUSTED for a request over a size cap (sequencing_problem.h).
SequencingProblem ProblemFromProto(const cellplan::v1::SequenceRequest& request,
                                   SolveOptions* options);

// Never throws: errors come back as a Status naming the field. The solve ends by `deadline` (the
// caller's; the budget used is the request's, cut to 90 % of the time left) and its large
// allocations are reserved against `memory` first (null = unaccounted).
Status HandleSequence(const cellplan::v1::SequenceRequest& request,
                      cellplan::v1::SequenceResponse* response,
                      std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max(),
                      limits::MemoryBudget* memory = nullptr);

}  // namespace cellplan::sequencing
