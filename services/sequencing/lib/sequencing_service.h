#pragma once
// The Sequence method, socket-free: proto request -> problem + options -> solve -> proto reply.
#include "cellplan/v1/sequencing.pb.h"
#include "common/status/status.h"
#include "services/sequencing/lib/sequencing_problem.h"
#include "services/sequencing/lib/solve_options.h"

namespace cellplan::sequencing {

inline constexpr double kDefaultTimeBudgetMs = 2000;

// Field paths follow the proto ("workpieces[2].grasp[0]"). Throws StatusError(INVALID_ARGUMENT)
// for negative budgets or unknown enum values.
SequencingProblem ProblemFromProto(const cellplan::v1::SequenceRequest& request,
                                   SolveOptions* options);

// Never throws: errors come back as a Status naming the field.
Status HandleSequence(const cellplan::v1::SequenceRequest& request,
                      cellplan::v1::SequenceResponse* response);

}  // namespace cellplan::sequencing
