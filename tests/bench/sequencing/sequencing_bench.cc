// Sequencing benchmark: prints markdown tables for tests/bench/REPORT.md.
//   sequencing_bench [--quick] [--gtsp-dir DIR]
// Table 1: thesis-like instances (UR5 preset limits and speeds, random configurations within the
// joint limits, 10 fixed seeds per size), cost-matrix construction included in the solve time.
// Table 2: the public GTSP library instances against their published optima.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/kinematics/robot_model.h"
#include "common/status/status.h"
#include "services/sequencing/lib/gtsp_file.h"
#include "services/sequencing/lib/gtsp_solver.h"
#include "services/sequencing/lib/lower_bound.h"
#include "services/sequencing/lib/random_instance.h"
#include "services/sequencing/lib/sequencing_solver.h"

namespace {

using namespace cellplan;
using namespace cellplan::sequencing;

struct Size {
  int workpieces, configs;
};

RandomInstanceSpec Ur5Spec(int workpieces, int configs, uint64_t seed) {
  const kinematics::RobotModel ur5 = kinematics::MakePresetRobot("ur5");
  RandomInstanceSpec s;
  s.workpieces = workpieces;
  s.grasp_configs = s.putaway_configs = configs;
  for (int j = 0; j < kinematics::kDof; ++j) {
    s.lower.push_back(ur5.lower[j]);
    s.upper.push_back(ur5.upper[j]);
    s.v_max.push_back(ur5.v_max[j]);
    s.a_max.push_back(ur5.a_max[j]);
  }
  s.seed = seed;
  return s;
}

// CPU time of this thread: the machine may be shared, so wall time alone can mislead.
double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

std::string Fmt(double x, const char* f = "%.3f") {
  if (std::isnan(x)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

void SequencingTable(bool quick, int only) {
  const std::vector<Size> sizes = {{3, 5}, {4, 5}, {5, 5}, {6, 5}, {5, 10}, {10, 10}, {12, 10},
                                   {15, 10}, {20, 10}, {25, 10}, {30, 10}, {40, 10}};
  const int instances = quick ? 3 : 10;
  const double ref_ms_40 = quick ? 1000 : 10000;
  const double ref_ms_other = quick ? 500 : 2000;
  std::printf("### Sequencing: thesis-like instances\n\n");
  std::printf("UR5 preset (180 deg/s, a_max %.4f rad/s^2 = kinematics::kDefaultAccelerationLimit), "
              "configurations uniform in the joint limits, %d instances per size (seeds size*1000+k), "
              "no dwell. `ours` = SolveSequencing with default options (auto: exact DP while it fits, "
              "else ILS), time includes the cost matrix. `optimum` = exact DP (proven) where it fits "
              "(<= 15 workpieces x 10); `ref` = best of an ILS run of %.1f s (40 x 10) / %.1f s (others, "
              "seed 99) where no proof is available. `NN` = nearest-neighbour baseline.\n\n",
              kinematics::kDefaultAccelerationLimit, instances, ref_ms_40 / 1000, ref_ms_other / 1000);
  std::printf("| workpieces x configs | ours: motion s | proven optimal | optimum s | gap to optimum %% "
              "| ref s | gap to ref %% | ours: mean ms | ours: max ms | ours: mean CPU ms | NN motion s | NN gap %% | NN ms |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  struct Summary {
    double gap_pct, ms;
    int proven;
  };
  std::map<int, Summary> by_workpieces_x5;  // for the thesis comparison (its sizes: 3..6 x 5)
  double ms_40 = NAN, gap_40 = NAN;
  for (const Size& sz : sizes) {
    if (only > 0 && sz.workpieces != only) continue;
    std::vector<double> ours, opt, ref, ms, cpu, nn, nn_ms, gap_opt, gap_ref, gap_nn;
    int proven = 0;
    for (int k = 0; k < instances; ++k) {
      const SequencingProblem p =
          MakeRandomInstance(Ur5Spec(sz.workpieces, sz.configs, sz.workpieces * 1000 + k));
      const double cpu0 = ThreadCpuMs();
      const SequencingSolution s = SolveSequencing(p, SolveOptions{});
      cpu.push_back(ThreadCpuMs() - cpu0);
      ours.push_back(s.motion_time_s);
      ms.push_back(s.stats.solve_ms);
      proven += s.proven_optimal;
      const SequencingSolution b = SolveSequencingNearestNeighbour(p);
      nn.push_back(b.motion_time_s);
      nn_ms.push_back(b.stats.solve_ms);
      double best = NAN;
      if (sz.workpieces <= 15) {
        SolveOptions e;
        e.solver = SolverChoice::kExact;
        e.time_budget_ms = 60000;
        best = s.proven_optimal ? s.motion_time_s : SolveSequencing(p, e).motion_time_s;
        opt.push_back(best);
        gap_opt.push_back(100 * (s.motion_time_s / best - 1));
      } else {
        SolveOptions r;
        r.solver = SolverChoice::kHeuristic;
        r.seed = 99;
        r.time_budget_ms = sz.workpieces == 40 ? ref_ms_40 : ref_ms_other;
        r.stall_iterations = 1ull << 62;  // run to the deadline
        best = std::min(SolveSequencing(p, r).motion_time_s, s.motion_time_s);
        ref.push_back(best);
        gap_ref.push_back(100 * (s.motion_time_s / best - 1));
      }
      gap_nn.push_back(100 * (b.motion_time_s / best - 1));
    }
    std::printf("| %d x %d | %.3f | %d/%d | %s | %s | %s | %s | %.2f | %.2f | %.2f | %.3f | %.2f | %.3f |\n",
                sz.workpieces, sz.configs, Mean(ours), proven, instances, Fmt(Mean(opt)).c_str(),
                Fmt(Mean(gap_opt), "%.3f").c_str(), Fmt(Mean(ref)).c_str(),
                Fmt(Mean(gap_ref), "%.3f").c_str(), Mean(ms), *std::max_element(ms.begin(), ms.end()),
                Mean(cpu), Mean(nn), Mean(gap_nn), Mean(nn_ms));
    std::fflush(stdout);
    if (sz.configs == 5) by_workpieces_x5[sz.workpieces] = {Mean(gap_opt), Mean(ms), proven};
    if (sz.workpieces == 40) {
      ms_40 = Mean(ms);
      gap_40 = Mean(gap_ref);
    }
  }
  std::printf("\n");

  // The thesis's own table (../shared/SEED.md): XPress optimum, OR-Tools greedy and tabu (20 ms).
  // Its instances were its own, so motion times are not comparable; gaps and times are.
  struct Thesis {
    int n;
    double opt, greedy, tabu, xpress_s, greedy_ms, tabu_ms;
  };
  const Thesis thesis[] = {{3, 9.734, 9.741, 9.741, 2.0, 6.1, 23.1},
                           {4, 12.325, 12.335, 12.335, 56, 8.8, 23.3},
                           {5, 15.594, 15.669, 15.669, 18.5 * 60, 8.6, 24.7},
                           {6, 15.175, 15.41, 15.371, 47 * 60, 12, 24.9}};
  std::printf("### Sequencing beside the thesis\n\n"
              "Gap = motion time above the proven optimum. Thesis: OR-Tools greedy descent and tabu "
              "search (20 ms limit) against the XPress MIP optimum, C#, its hardware (2019), on its "
              "own instances: the gaps measure the same quantity (on different instances); the "
              "times are listed, not divided, as hardware, language and instances differ. XPress "
              "proved optimality, which our exact DP also does, so its proof time is not set "
              "beside our solve time.\n\n");
  std::printf("| workpieces x 5 | thesis greedy gap %% | thesis tabu gap %% | ours gap %% | ours proven "
              "| thesis greedy ms | thesis tabu ms | ours ms |\n"
              "|---|---|---|---|---|---|---|---|\n");
  for (const Thesis& t : thesis) {
    const auto it = by_workpieces_x5.find(t.n);
    if (it == by_workpieces_x5.end()) continue;
    const Summary& o = it->second;
    std::printf("| %d | %.2f | %.2f | %.3f | %d/%d | %.1f | %.1f | %.3f |\n", t.n,
                100 * (t.greedy / t.opt - 1), 100 * (t.tabu / t.opt - 1), o.gap_pct, o.proven,
                instances, t.greedy_ms, t.tabu_ms, o.ms);
  }
  if (!std::isnan(ms_40)) {
    std::printf("\nAt 40 workpieces x 10 the thesis's sequencing took 91.8 ms (its workflow table, no "
                "optimum known); ours %.2f ms (other hardware, language and instances), %.3f %% "
                "above the best %.0f s run.\n",
                ms_40, gap_40, ref_ms_40 / 1000);
  }
  std::printf("\n");
}

void GtspTable(const std::string& dir, bool quick) {
  std::ifstream in(dir + "/optima.csv");
  if (!in) {
    std::printf("(no %s/optima.csv; GTSP table skipped)\n", dir.c_str());
    return;
  }
  std::printf("### Generic GTSP mode: public GTSP library\n\n");
  std::printf("`auto` = SolveGtsp default (exact DP while its estimate fits 4e8 operations, else ILS "
              "with the default stall rule), budget 10 s; `ILS` = heuristic only, seed 1, default stall "
              "rule. Times include building the solver's graph, not reading the file.\n\n");
  std::printf("| instance | nodes | sets | optimum | auto cost | gap %% | proven | auto ms | ILS cost | ILS gap %% | ILS ms |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::string line;
  std::getline(in, line);  // header
  std::vector<double> gaps_auto, gaps_ils;
  while (std::getline(in, line)) {
    const size_t comma = line.find(',');
    if (comma == std::string::npos) continue;
    const std::string name = line.substr(0, comma);
    const double optimum = std::stod(line.substr(comma + 1));
    GtspFile f;
    try {
      f = ReadGtspFile(dir + "/" + name + ".gtsp");
    } catch (const StatusError& e) {
      std::printf("| %s | error: %s |\n", name.c_str(), e.what());
      continue;
    }
    if (quick && f.problem.num_nodes > 110) continue;
    SolveOptions a;
    a.time_budget_ms = 10000;
    const GtspSolution sa = SolveGtsp(f.problem, a);
    SolveOptions h;
    h.solver = SolverChoice::kHeuristic;
    h.time_budget_ms = 10000;
    const GtspSolution sh = SolveGtsp(f.problem, h);
    const double ga = 100 * (sa.cost / optimum - 1), gh = 100 * (sh.cost / optimum - 1);
    gaps_auto.push_back(ga);
    gaps_ils.push_back(gh);
    std::printf("| %s | %d | %zu | %.0f | %.0f | %.2f | %s | %.1f | %.0f | %.2f | %.1f |\n", name.c_str(),
                f.problem.num_nodes, f.problem.clusters.size(), optimum, sa.cost, ga,
                sa.proven_optimal ? "yes" : "no", sa.stats.solve_ms, sh.cost, gh, sh.stats.solve_ms);
    std::fflush(stdout);
  }
  std::printf("\nMean gap: auto %.3f %%, ILS %.3f %% over %zu instances.\n\n", Mean(gaps_auto),
              Mean(gaps_ils), gaps_auto.size());
}

// Sequencing as the gateway runs it (issue 16): its 25 ms budget (OrchestratorOptions::
// default_sequencing_budget_ms) with the cost matrix inside it, its 16 candidates per stage
// (max_candidates), 20 and 40 workpieces; the gap to a true lower bound (the assignment bound of
// lower_bound.h) besides the gap to a long ILS run.
void GatewayConfigTable(int instances) {
  std::printf("### Sequencing in the gateway's configuration\n\n"
              "25 ms budget per call (the gateway's default), wall time includes the cost matrix; "
              "16 grasp and 16 put-down candidates per workpiece (the gateway's max_candidates); "
              "random UR5 instances (configurations uniform in the joint limits, seeds size*7000+k, "
              "not demo-cell IK candidates), %d per size. `bound` = the assignment lower bound "
              "(services/sequencing/lib/lower_bound.h, proven <= the optimum); `ref` = ILS run for "
              "2 s (seed 99).\n\n"
              "| workpieces x candidates | 25 ms: motion s | wall ms (mean, max) | cost matrix ms | "
              "gap to ref %% | ref s | bound s | gap to bound %% (25 ms) | gap to bound %% (ref) |\n"
              "|---|---|---|---|---|---|---|---|---|\n", instances);
  for (int n : {20, 40}) {
    std::vector<double> ours, wall, matrix, ref, bound, gap_ref, gap_b, gap_b_ref;
    for (int k = 0; k < instances; ++k) {
      const SequencingProblem p = MakeRandomInstance(Ur5Spec(n, 16, n * 7000 + k));
      SolveOptions g;
      g.time_budget_ms = 25;
      const auto t0 = std::chrono::steady_clock::now();
      const SequencingSolution s = SolveSequencing(p, g);
      wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      matrix.push_back(s.stats.cost_matrix_ms);
      ours.push_back(s.motion_time_s);
      SolveOptions r;
      r.solver = SolverChoice::kHeuristic;
      r.seed = 99;
      r.time_budget_ms = 2000;
      r.stall_iterations = 1ull << 62;
      const double best = std::min(SolveSequencing(p, r).motion_time_s, s.motion_time_s);
      ref.push_back(best);
      const double lb = AssignmentLowerBound(p);
      bound.push_back(lb);
      gap_ref.push_back(100 * (s.motion_time_s / best - 1));
      gap_b.push_back(100 * (s.motion_time_s / lb - 1));
      gap_b_ref.push_back(100 * (best / lb - 1));
    }
    std::printf("| %d x 16 | %.3f | %.1f, %.1f | %.1f | %.2f | %.3f | %.3f | %.1f | %.1f |\n", n,
                Mean(ours), Mean(wall), *std::max_element(wall.begin(), wall.end()), Mean(matrix),
                Mean(gap_ref), Mean(ref), Mean(bound), Mean(gap_b), Mean(gap_b_ref));
    std::fflush(stdout);
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  int only = 0;       // --only W: just the rows with W workpieces (for tuning)
  bool gtsp = true;
  bool gateway_config = false;  // --gateway-config: only that table
  std::string dir = std::string(CELLPLAN_SOURCE_DIR) + "/tests/data/gtsplib";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) quick = true;
    else if (std::strcmp(argv[i], "--gtsp-dir") == 0 && i + 1 < argc) dir = argv[++i];
    else if (std::strcmp(argv[i], "--gateway-config") == 0) gateway_config = true;
    else if (std::strcmp(argv[i], "--only") == 0 && i + 1 < argc) only = std::atoi(argv[++i]), gtsp = false;
    else {
      std::fprintf(stderr, "usage: sequencing_bench [--quick] [--gtsp-dir DIR] [--only WORKPIECES] "
                           "[--gateway-config]\n");
      return 2;
    }
  }
  double load[3] = {0, 0, 0};
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf %lf %lf", &load[0], &load[1], &load[2]) != 3) load[0] = -1;
    std::fclose(f);
  }
  std::printf("Load average at start: %.2f (other work on the machine inflates wall times; the CPU "
              "column is this thread's CPU time).\n\n", load[0]);
  std::printf("Measured with `sequencing_bench%s` (%s build), %u hardware threads, single-threaded solver.\n\n",
              quick ? " --quick" : "", CELLPLAN_BUILD_TYPE, std::thread::hardware_concurrency());
  if (gateway_config) {
    GatewayConfigTable(quick ? 3 : 5);
    return 0;
  }
  SequencingTable(quick, only);
  GatewayConfigTable(quick ? 3 : 5);
  if (gtsp) GtspTable(dir, quick);
  return 0;
}
