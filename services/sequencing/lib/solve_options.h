#pragma once
// How a sequencing or GTSP solve is run, and what it reports about itself.
#include <chrono>
#include <cstdint>
#include <string>

#include "common/limits/memory_budget.h"

namespace cellplan::sequencing {

enum class SolverChoice {
  kAuto,       // exact while it fits the budgets, otherwise the heuristic
  kExact,      // exact or RESOURCE_EXHAUSTED
  kHeuristic,  // iterated local search only
};

struct SolveOptions {
  SolverChoice solver = SolverChoice::kAuto;
  double time_budget_ms = 2000;  // wall time for the whole solve; the heuristic stops at it
  uint64_t seed = 1;
  // The exact solver is used (kAuto) only while its estimated work and memory fit these, and its
  // estimated time (at 1e9 operations/s) is at most half of time_budget_ms.
  double exact_max_ops = 4e8;             // estimated inner-loop operations
  double exact_max_bytes = 512.0 * (1 << 20);
  // Heuristic stopping rules besides the deadline (0 = unlimited). Reaching them before the
  // deadline makes the answer independent of machine speed.
  uint64_t max_iterations = 0;
  uint64_t stall_iterations = 0;  // perturbations without improving the best; 0 = auto (by size)
  // The cost matrices, the solver's graph and the exact solver's tables are reserved against it
  // before they are built (RESOURCE_EXHAUSTED when they do not fit); null = not accounted.
  limits::MemoryBudget* memory = nullptr;
  // The caller's deadline (the RPC's): the cost matrix checks it per row and ends the solve with
  // DEADLINE_EXCEEDED once it passes. time_budget_ms bounds the solver after the matrix.
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
};

struct SolveStats {
  std::string solver;  // "exact-dp", "heuristic-ils", "trivial"
  double solve_ms = 0;
  double cost_matrix_ms = 0;
  uint64_t iterations = 0;
  uint64_t states = 0;
  double lower_bound = 0;  // the optimum when proven, else 0 (unknown)
};

}  // namespace cellplan::sequencing
