#include "services/sequencing/lib/gtsp_solver.h"

#include <chrono>
#include <string>

#include "common/status/status.h"
#include "services/sequencing/lib/cluster_graph.h"
#include "services/sequencing/lib/exact_dp.h"
#include "services/sequencing/lib/ils_solver.h"
#include "services/sequencing/lib/nearest_neighbour.h"

namespace cellplan::sequencing {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

[[noreturn]] void ThrowNoTour(const std::string& how) {
  throw StatusError(Status{StatusCode::kFailedPrecondition,
                           how + ": every tour uses a forbidden (missing) arc", "forbidden"});
}

// Node precedence can leave clusters that no order reaches: FAILED_PRECONDITION naming them.
void CheckReachable(const GtspProblem& problem) {
  if (problem.node_after.empty()) return;
  const std::vector<int> missing = UnreachableClusters(problem);
  if (missing.empty()) return;
  std::string text;
  for (int c : missing) text += (text.empty() ? "" : ", ") + std::to_string(c);
  throw StatusError(Status{StatusCode::kFailedPrecondition,
                           "no visiting order reaches clusters " + text +
                               " (every node waits for a cluster that cannot come first)",
                           "node_after"});
}

}  // namespace

uint64_t DefaultStallIterations(int num_clusters) { return 100 + 8ull * num_clusters; }

GtspSolution SolveGtsp(const GtspProblem& problem, const SolveOptions& options) {
  const Clock::time_point t0 = Clock::now();
  ValidateGtspProblem(problem);
  CheckReachable(problem);
  if (!(options.time_budget_ms > 0)) ThrowInvalidArgument("time_budget_ms", "must be positive");
  const auto budget = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double, std::milli>(options.time_budget_ms));
  const Clock::time_point deadline = t0 + budget;
  limits::Reservation graph_memory, exact_memory;
  if (options.memory) {
    // The solver's graph: cost and its transpose over n + 1 nodes, and the precedence closure.
    const uint64_t n = static_cast<uint64_t>(problem.num_nodes) + 1, m = problem.clusters.size() + 1;
    const uint64_t bytes = limits::SatAdd(limits::SatMul(limits::SatMul(n, n), 2 * sizeof(double)),
                                          limits::SatMul(m, m));
    graph_memory = options.memory->Reserve(bytes, "the solver graph of " + std::to_string(n - 1) + " nodes");
  }
  const ClusterGraph g = BuildClusterGraph(problem);

  GtspSolution out;
  bool fits_memory = g.m - 1 <= kExactMaxClusters && EstimateExactBytes(g) <= options.exact_max_bytes;
  if (fits_memory && options.memory) {
    const bool wanted = options.solver == SolverChoice::kExact || options.solver == SolverChoice::kAuto;
    if (wanted) {
      const Status s = options.memory->TryReserve(static_cast<uint64_t>(EstimateExactBytes(g)),
                                                  "the exact solver's tables", &exact_memory);
      if (!s.ok()) {
        if (options.solver == SolverChoice::kExact) throw StatusError(Status{s.code, s.message, "solver"});
        fits_memory = false;  // auto: the heuristic needs only the graph
      }
    }
  }
  // Measured: the DP runs at about 1e9 estimated operations per CPU second; ask for half the budget.
  const double exact_ms = EstimateExactOps(g) / 1e6;
  const bool fits = fits_memory && EstimateExactOps(g) <= options.exact_max_ops &&
                    exact_ms <= 0.5 * options.time_budget_ms;
  if (options.solver == SolverChoice::kExact && !fits_memory) {
    throw StatusError(Status{StatusCode::kResourceExhausted,
                             "exact solver needs about " +
                                 std::to_string(EstimateExactBytes(g) / (1 << 20)) +
                                 " MiB for " + std::to_string(g.m - 1) + " clusters",
                             "solver"});
  }
  if (options.solver == SolverChoice::kExact ||
      (options.solver == SolverChoice::kAuto && fits)) {
    // In auto mode leave part of the budget to the heuristic in case the estimate was wrong.
    const Clock::time_point dp_deadline =
        options.solver == SolverChoice::kExact ? deadline : t0 + budget * 7 / 10;
    ExactResult exact = SolveExactDp(g, dp_deadline);
    out.stats.states = exact.states;
    if (exact.status == ExactStatus::kInfeasible) ThrowNoTour("exact solver proved");
    if (exact.status == ExactStatus::kOptimal) {
      out.tour = ToProblemTour(g, exact.nodes);
      out.cost = TourCost(problem, out.tour);
      out.proven_optimal = true;
      out.stats.solver = "exact-dp";
      out.stats.lower_bound = out.cost;
      out.stats.solve_ms = MsSince(t0);
      return out;
    }
    if (options.solver == SolverChoice::kExact) {
      throw StatusError(Status{StatusCode::kDeadlineExceeded,
                               "exact solver did not finish within " +
                                   std::to_string(options.time_budget_ms) + " ms",
                               "time_budget_ms"});
    }
  }
  IlsOptions ils;
  ils.deadline = deadline;
  ils.seed = options.seed;
  ils.max_iterations = options.max_iterations;
  ils.stall_iterations =
      options.stall_iterations ? options.stall_iterations : DefaultStallIterations(g.m);
  IlsResult h = SolveIls(g, NearestNeighbourTour(g), ils);
  if (h.cost >= kPenaltyThreshold) ThrowNoTour("heuristic found no tour that avoids them");
  out.tour = ToProblemTour(g, h.nodes);
  out.cost = TourCost(problem, out.tour);
  out.stats.solver = "heuristic-ils";
  out.stats.iterations = h.iterations;
  out.stats.solve_ms = MsSince(t0);
  return out;
}

GtspSolution SolveGtspNearestNeighbour(const GtspProblem& problem) {
  const Clock::time_point t0 = Clock::now();
  ValidateGtspProblem(problem);
  CheckReachable(problem);
  const ClusterGraph g = BuildClusterGraph(problem);
  GtspSolution out;
  out.tour = ToProblemTour(g, NearestNeighbourTour(g));
  out.cost = TourCost(problem, out.tour);
  out.stats.solver = "nearest-neighbour";
  out.stats.solve_ms = MsSince(t0);
  return out;
}

}  // namespace cellplan::sequencing
