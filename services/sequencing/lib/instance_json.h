#pragma once
// The offline instance file of `cellplan-seq --solve` (JSON) and the JSON printed for answers.
//   {"start": [q..], "end": [q..], "v_max": [..] or x, "a_max": [..] or x, "dwell_s": x,
//    "workpieces": [{"id": "a", "grasp": [[q..]..], "putaway": [[q..]..]}],
//    "precedence": [["a", "b"]..]}
// Optional: grasp_dwell_s / putaway_dwell_s (instead of dwell_s, which sets both),
// solver ("auto" | "exact" | "heuristic"), time_budget_ms, seed.
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "services/sequencing/lib/gtsp_file.h"
#include "services/sequencing/lib/gtsp_solver.h"
#include "services/sequencing/lib/sequencing_problem.h"
#include "services/sequencing/lib/sequencing_solver.h"
#include "services/sequencing/lib/solve_options.h"

namespace cellplan::sequencing {

// Throws StatusError(INVALID_ARGUMENT) naming the field ("workpieces[1].grasp[0][2]") or, for
// malformed JSON, "json" with the parser's byte position. Options fields update *options.
SequencingProblem ParseInstanceJson(const std::string& text, SolveOptions* options);

nlohmann::json SolutionToJson(const SequencingSolution& solution);
nlohmann::json GtspSolutionToJson(const GtspFile& file, const GtspSolution& solution);

SolverChoice ParseSolverChoice(const std::string& name, const std::string& field);

}  // namespace cellplan::sequencing
