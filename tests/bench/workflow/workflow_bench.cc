// The whole workflow through the real processes (gateway, IK, sequencing, path), as a cell
// controller sees it: for 5, 10, 20, 40 demo-cell workpieces x N seeds (gen-task), one Plan call
// each, timed on the client side, with the thesis's figures beside ours. Prints markdown.
//   workflow_bench [--quick] [--gateway ENDPOINT] [--seeds N] [--no-linear]
// Without --gateway the processes are started via deploy/launch.sh (private port base and run
// directory, binaries next to this one) and stopped at exit.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "cellplan/v1/gateway.pb.h"
#include "common/config/cell_file.h"
#include "common/kinematics/robot_proto.h"
#include "common/motion/motion_time.h"
#include "common/rpc/client.h"
#include "gateway/client/gen_task.h"
#include "tests/support/roadmap_wait.h"

namespace {

using namespace cellplan;
using Clock = std::chrono::steady_clock;

std::string g_launch_env;  // "VAR=.. VAR=.." for deploy/launch.sh, empty when not started here

void StopProcesses() {
  if (g_launch_env.empty()) return;
  const std::string cmd = g_launch_env + " '" CELLPLAN_SOURCE_DIR "/deploy/launch.sh' down >&2";
  g_launch_env.clear();
  if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "workflow_bench: launch.sh down failed\n");
}

void OnSignal(int sig) {
  StopProcesses();
  std::_Exit(128 + sig);
}

struct Run {
  bool ok = false;
  bool partial = false;
  double ik_ms = 0, seq_ms = 0, path_ms = 0, whole_ms = 0, first_ms = 0, gw_first_ms = 0;
  double seq_motion_s = 0, path_motion_s = 0;
  int rounds = 0;
  // Transfer moves only (kind TRANSFER, not a put-back): executed duration and the straight joint
  // move between the same configurations, timed here by common/motion (not the service's field).
  double transfer_exec_s = 0, transfer_straight_s = 0;
  // The same per category of transfer ("carry/roadmap", "empty/direct", ...): moves, exec, straight.
  std::map<std::string, std::array<double, 3>> transfer_by;
  std::vector<v1::ImproveRound> improve;
  std::string improve_stopped;
  std::string error;
};

// How a plan is asked for (the A/B and the budget sweep).
struct Ask {
  bool straight_line = false;
  double improve_budget_ms = 0;  // 0 = the gateway's default
};

kinematics::RobotModel g_robot;  // the demo cell's, for the straight move times
// --no-linear: approach 0 and retreat 0 in every task (transfers only), the plans commits before
// approach/retreat (issue #15) made, so their motion times compare.
bool g_no_linear = false;
// --random-tray: gen-task's random layout (pieces anywhere on the tray, at most 24).
bool g_random_tray = false;

Run PlanOnce(rpc::Client& client, const config::CellFile& cell, int n, uint64_t seed,
             const Ask& ask = {}) {
  v1::PlanRequest request;
  *request.mutable_robot() = cell.robot;
  *request.mutable_cell() = cell.cell;
  *request.mutable_task() = client::GenerateDemoTask(
      {n, seed, g_random_tray ? client::TrayLayout::kRandom : client::TrayLayout::kGrid});
  if (g_no_linear) {
    request.mutable_task()->mutable_linear()->set_approach(0);
    request.mutable_task()->mutable_linear()->set_retreat(0);
  }
  request.mutable_options()->set_seed(seed);
  request.mutable_options()->set_straight_line_sequencing(ask.straight_line);
  request.mutable_options()->set_improve_budget_ms(ask.improve_budget_ms);
  Run run;
  v1::PlanSummary summary;
  bool has_summary = false;
  const Clock::time_point t0 = Clock::now();
  rpc::CallOptions call;
  call.deadline = std::chrono::milliseconds(600000);
  Status s = client.CallStream<v1::PlanEvent>(
      "cellplan.v1.Gateway/Plan", request,
      [&](const v1::PlanEvent& e) {
        if (e.has_segment() && e.segment().index() == 0)
          run.first_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        if (e.has_segment() && e.segment().kind() == v1::SEGMENT_KIND_TRANSFER &&
            e.segment().from() != e.segment().to() && e.segment().segment().points_size() > 0) {
          const auto& pts = e.segment().segment().points();
          kinematics::Joints a{}, b{};
          for (int j = 0; j < kinematics::kDof; ++j) {
            a[j] = pts[0].q(j);
            b[j] = pts[pts.size() - 1].q(j);
          }
          const double straight = motion::MoveTime(a, b, g_robot.v_max, g_robot.a_max);
          run.transfer_exec_s += e.segment().segment().duration_s();
          run.transfer_straight_s += straight;
          auto& by = run.transfer_by[(e.segment().holding().empty() ? "empty/" : "carry/") +
                                     e.segment().segment().planner()];
          by[0] += 1;
          by[1] += e.segment().segment().duration_s();
          by[2] += straight;
        }
        if (e.has_summary()) {
          summary = e.summary();
          has_summary = true;
        }
      },
      call);
  run.whole_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  if (!s.ok() || !has_summary) {
    run.error = s.ok() ? "no summary" : s.ToString();
    return run;
  }
  run.ok = true;
  run.partial = summary.status() == v1::PLAN_PARTIAL;
  run.ik_ms = summary.timing().ik_ms();
  run.seq_ms = summary.timing().sequencing_ms();
  run.path_ms = summary.timing().path_planning_ms();
  run.gw_first_ms = summary.timing().first_segment_ms();
  run.seq_motion_s = summary.sequence_motion_time_s();
  run.path_motion_s = summary.motion_time_s();
  run.rounds = static_cast<int>(summary.resequence_rounds());
  run.improve.assign(summary.improve_rounds().begin(), summary.improve_rounds().end());
  run.improve_stopped = summary.improve_stopped();
  return run;
}

struct Stat {
  double sum = 0, max = 0;
  int n = 0;
  void Add(double v) {
    sum += v;
    max = n == 0 ? v : std::max(max, v);
    ++n;
  }
  double Mean() const { return n ? sum / n : 0; }
};

std::string F(double v, int digits = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

struct Thesis {
  int wp;
  double ik, seq, path, whole, first, seq_motion, path_motion;
};
constexpr Thesis kThesis[] = {
    {5, 464, 9.5, 8957, 9431, 1545, 18.3, 22.5},
    {10, 910, 9.5, 21393, 22313, 2376, 35.5, 44.7},
    {20, 1652, 26.6, 41525, 43204, 2861, 75.9, 95.9},
    {40, 3582, 91.8, 84073, 87746, 5103, 145.9, 186.0},
};

// Issue 16's A/B: path-aware sequencing on vs off (PlanOptions.straight_line_sequencing) on the
// same unseen tasks, interleaved per task (the order alternates), then the improvement budget
// swept on the same tasks. Prints markdown.
void RunAb(rpc::Client& client, const config::CellFile& cell, const std::vector<int>& sizes,
           int seeds, uint64_t seed_base, const std::vector<double>& budgets, double on_budget_ms) {
  struct Side {
    Stat ratio, exec, straight, whole, path, first, rounds;
    int failed = 0, partial = 0;
    std::map<std::string, std::array<double, 3>> by;  // summed over the runs
    void Add(const Run& r) {
      if (!r.ok) {
        ++failed;
        return;
      }
      for (const auto& [k, v] : r.transfer_by)
        for (int i = 0; i < 3; ++i) by[k][i] += v[i];
      partial += r.partial;
      ratio.Add(r.transfer_straight_s > 0 ? r.transfer_exec_s / r.transfer_straight_s : 0);
      exec.Add(r.transfer_exec_s);
      straight.Add(r.transfer_straight_s);
      whole.Add(r.whole_ms);
      path.Add(r.path_ms);
      first.Add(r.first_ms);
      rounds.Add(static_cast<double>(r.improve.size()));
    }
  };
  struct RoundStat {
    Stat gain_pct, ms, moves;
  };
  std::printf("| workpieces | tasks | transfer exec / straight, off | on | transfer exec s, off | on "
              "| change | whole workflow ms, off | on | change | first segment ms, off | on "
              "| improvement rounds (mean) | PARTIAL/failed off, on |\n"
              "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
  std::map<int, std::vector<RoundStat>> per_round;
  std::map<int, std::pair<Side, Side>> sides;  // off, on per size: the categories table
  for (int n : sizes) {
    Side& off = sides[n].first;
    Side& on = sides[n].second;
    for (int k = 0; k < seeds; ++k) {
      const uint64_t seed = seed_base + static_cast<uint64_t>(k);
      for (int side = 0; side < 2; ++side) {
        const bool aware = (side == 0) == (k % 2 == 1);  // alternate which goes first
        Ask ask;
        ask.straight_line = !aware;
        ask.improve_budget_ms = aware ? on_budget_ms : 0;  // the gateway's default is no rounds
        const Run r = PlanOnce(client, cell, n, seed, ask);
        std::fprintf(stderr,
                     "[workflow_bench ab] %d wp seed %llu %s: %s ratio %.3f whole %.1f ms, %zu "
                     "rounds (%s)\n",
                     n, static_cast<unsigned long long>(seed), aware ? "on" : "off",
                     r.ok ? "ok" : r.error.c_str(),
                     r.transfer_straight_s > 0 ? r.transfer_exec_s / r.transfer_straight_s : 0,
                     r.whole_ms, r.improve.size(), r.improve_stopped.c_str());
        (aware ? on : off).Add(r);
        if (aware && r.ok) {
          auto& rs = per_round[n];
          for (size_t i = 0; i < r.improve.size(); ++i) {
            if (rs.size() <= i) rs.resize(i + 1);
            const auto& ir = r.improve[i];
            rs[i].gain_pct.Add(ir.before_s() > 0 ? 100 * (ir.before_s() - ir.after_s()) / ir.before_s() : 0);
            rs[i].ms.Add(ir.ms());
            rs[i].moves.Add(ir.estimated_moves());
          }
        }
      }
    }
    const auto pct = [](double a, double b) { return b > 0 ? F(100 * (a - b) / b, 1) + " %" : "-"; };
    std::printf("| %d | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %d/%d, %d/%d |\n", n,
                seeds, F(off.ratio.Mean(), 3).c_str(), F(on.ratio.Mean(), 3).c_str(),
                F(off.exec.Mean(), 2).c_str(), F(on.exec.Mean(), 2).c_str(),
                pct(on.exec.Mean(), off.exec.Mean()).c_str(), F(off.whole.Mean()).c_str(),
                F(on.whole.Mean()).c_str(), pct(on.whole.Mean(), off.whole.Mean()).c_str(),
                F(off.first.Mean()).c_str(), F(on.first.Mean()).c_str(),
                F(on.rounds.Mean(), 2).c_str(), off.partial, off.failed, on.partial, on.failed);
  }
  std::printf("\nWhere the transfers' excess over the straight moves is (the runs above, summed "
              "over the tasks): per category of transfer (held or not / the planner that answered), "
              "its moves, executed and straight seconds, ratio, and share of the total excess "
              "(executed - straight).\n\n| workpieces | side | category | moves | exec s | straight s "
              "| exec / straight | share of excess |\n|---:|---|---|---:|---:|---:|---:|---:|\n");
  for (const auto& [n, pair] : sides) {
    for (int k = 0; k < 2; ++k) {
      const Side& sd = k ? pair.second : pair.first;
      double excess = 0;
      for (const auto& [c, v] : sd.by) excess += v[1] - v[2];
      for (const auto& [c, v] : sd.by)
        std::printf("| %d | %s | %s | %.0f | %s | %s | %s | %s %% |\n", n, k ? "on" : "off",
                    c.c_str(), v[0], F(v[1], 2).c_str(), F(v[2], 2).c_str(),
                    F(v[2] > 0 ? v[1] / v[2] : 0, 3).c_str(),
                    F(excess > 0 ? 100 * (v[1] - v[2]) / excess : 0, 1).c_str());
    }
  }
  std::printf("\nWhat each improvement round bought (path-aware runs above): the order's motion "
              "time by the costs known in that round, before -> after choosing again.\n\n"
              "| workpieces | round | runs | gain (mean) | round ms (mean) | moves estimated (mean) |\n"
              "|---:|---:|---:|---:|---:|---:|\n");
  for (const auto& [n, rs] : per_round)
    for (size_t i = 0; i < rs.size(); ++i)
      std::printf("| %d | %zu | %d | %s %% | %s | %s |\n", n, i + 1, rs[i].gain_pct.n,
                  F(rs[i].gain_pct.Mean(), 2).c_str(), F(rs[i].ms.Mean()).c_str(),
                  F(rs[i].moves.Mean(), 0).c_str());
  if (budgets.empty()) return;
  const int n = sizes.back();
  std::printf("\nImprovement budget sweep, %d workpieces, the same tasks, path-aware "
              "(PlanOptions.improve_budget_ms).\n\n"
              "| budget ms | transfer exec / straight | transfer exec s | whole workflow ms "
              "| first segment ms | rounds (mean) |\n|---:|---:|---:|---:|---:|---:|\n", n);
  for (double b : budgets) {
    Side side;
    for (int k = 0; k < seeds; ++k) {
      Ask ask;
      ask.improve_budget_ms = b;
      side.Add(PlanOnce(client, cell, n, seed_base + static_cast<uint64_t>(k), ask));
    }
    std::printf("| %s | %s | %s | %s | %s | %s |\n", F(b, 0).c_str(), F(side.ratio.Mean(), 3).c_str(),
                F(side.exec.Mean(), 2).c_str(), F(side.whole.Mean()).c_str(),
                F(side.first.Mean()).c_str(), F(side.rounds.Mean(), 2).c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Whole-workflow benchmark through the real processes; prints markdown."};
  bool quick = false;
  int seeds = 0;
  std::string gateway;
  app.add_flag("--quick", quick, "3 seeds per size instead of 10");
  app.add_option("--seeds", seeds, "seeds per size (overrides --quick)")->check(CLI::Range(1, 1000));
  app.add_option("--gateway", gateway, "use this running gateway instead of starting the processes");
  bool ab = false;
  uint64_t seed_base = 101;
  std::vector<int> ab_sizes{20, 40};
  std::vector<double> budgets;
  double ab_budget_ms = 100;
  app.add_option("--ab-budget-ms", ab_budget_ms, "A/B: the path-aware side's improvement budget")
      ->check(CLI::Range(1.0, 10000.0));
  app.add_flag("--ab", ab, "only issue 16's A/B: path-aware sequencing on vs off, unseen tasks");
  app.add_option("--seed-base", seed_base, "A/B: first gen-task seed (default 101, unseen elsewhere)");
  app.add_option("--ab-sizes", ab_sizes, "A/B: workpiece counts")->check(CLI::Range(1, 40));
  app.add_option("--budgets", budgets, "A/B: improvement budgets (ms) to sweep at the largest size")
      ->check(CLI::Range(1.0, 10000.0));
  app.add_flag("--no-linear", g_no_linear,
               "approach 0 and retreat 0 in every task (transfers only, as before issue #15)");
  app.add_flag("--random-tray", g_random_tray,
               "gen-task --layout random (pieces anywhere on the tray; sizes up to 24)");
  CLI11_PARSE(app, argc, argv);
  if (seeds == 0) seeds = quick ? 3 : 10;

  const bool started_here = gateway.empty();
  if (started_here) {
    const int port_base = 20000 + static_cast<int>(getpid() % 400) * 50;
    char dir_template[] = "/tmp/workflow_bench.XXXXXX";
    const char* run_dir = mkdtemp(dir_template);
    if (!run_dir) {
      std::perror("workflow_bench: mkdtemp");
      return 1;
    }
    const char* bin_env = std::getenv("CELLPLAN_BIN_DIR");
    const std::string bin = bin_env && *bin_env ? bin_env : CELLPLAN_BIN_DIR;
    g_launch_env = "CELLPLAN_RUN_DIR='" + std::string(run_dir) + "' CELLPLAN_PORT_BASE=" +
                   std::to_string(port_base) + " CELLPLAN_BIN_DIR='" + bin + "'";
    std::atexit(StopProcesses);
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    const std::string cmd = g_launch_env + " '" CELLPLAN_SOURCE_DIR "/deploy/launch.sh' up >&2";
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "workflow_bench: deploy/launch.sh up failed (logs in %s)\n", run_dir);
      return 1;
    }
    gateway = "tcp://127.0.0.1:" + std::to_string(port_base);
  }

  config::CellFile cell;
  try {
    cell = config::LoadCellFile(CELLPLAN_SOURCE_DIR "/deploy/demo/cell.yaml");
  } catch (const StatusError& e) {
    std::fprintf(stderr, "workflow_bench: %s\n", e.status().ToString().c_str());
    return 1;
  }
  rpc::ClientOptions co;
  co.endpoints = {gateway};
  co.max_attempts = 1;
  rpc::Client client(co);
  g_robot = kinematics::RobotFromProto(cell.robot);

  // The path service builds its roadmaps in the background (about 12 s without a cache file):
  // measure the steady state, not that build.
  if (started_here) {
    const int port_base = std::stoi(gateway.substr(gateway.rfind(':') + 1));
    if (!testing::WaitRoadmapsBuilt("tcp://127.0.0.1:" + std::to_string(port_base + 3), cell.robot,
                                    cell.cell, std::chrono::minutes(3))) {
      std::fprintf(stderr, "workflow_bench: roadmaps not built after 3 min\n");
      return 1;
    }
  }
  // Warm-up: caches of the services (cell models) on the first plans.
  for (int i = 0; i < 2; ++i) {
    Run w = PlanOnce(client, cell, 10, 1000 + i);
    if (!w.ok) {
      std::fprintf(stderr, "workflow_bench: warm-up plan failed: %s\n", w.error.c_str());
      return 1;
    }
  }

  if (ab) {
    std::printf("Measured by `workflow_bench --ab --seeds %d --seed-base %llu` (gen-task seeds "
                "%llu..%llu, random tray positions and yaws per seed), one replica per service, "
                "%ld cores; load average at start: see the report.\n\n",
                seeds, static_cast<unsigned long long>(seed_base),
                static_cast<unsigned long long>(seed_base),
                static_cast<unsigned long long>(seed_base + seeds - 1), sysconf(_SC_NPROCESSORS_ONLN));
    RunAb(client, cell, ab_sizes, seeds, seed_base, budgets, ab_budget_ms);
    std::fflush(stdout);
    StopProcesses();
    return 0;
  }

  struct Row {
    int wp = 0;
    Stat ik, seq, path, whole, first, gw_first, seq_motion, path_motion, ratio;
    int partial = 0, failed = 0, runs = 0;
  };
  std::vector<Row> rows;
  for (const auto& th : kThesis) {
    Row row;
    row.wp = th.wp;
    for (int s = 1; s <= seeds; ++s) {
      Run r = PlanOnce(client, cell, th.wp, static_cast<uint64_t>(s));
      ++row.runs;
      std::fprintf(stderr, "[workflow_bench] %d wp seed %d: %s first %.1f ms whole %.1f ms\n",
                   th.wp, s, r.ok ? (r.partial ? "PARTIAL" : "OK") : r.error.c_str(),
                   r.first_ms, r.whole_ms);
      if (!r.ok) {
        ++row.failed;
        continue;
      }
      row.partial += r.partial;
      row.ik.Add(r.ik_ms);
      row.seq.Add(r.seq_ms);
      row.path.Add(r.path_ms);
      row.whole.Add(r.whole_ms);
      row.first.Add(r.first_ms);
      row.gw_first.Add(r.gw_first_ms);
      row.seq_motion.Add(r.seq_motion_s);
      row.path_motion.Add(r.path_motion_s);
      if (r.seq_motion_s > 0) row.ratio.Add(r.path_motion_s / r.seq_motion_s);
    }
    rows.push_back(row);
  }

  std::printf(
      "Measured by `workflow_bench%s` through the real processes (cellplan-gateway, -ik, -seq, -path; one "
      "replica each, %s) on this machine (%ld cores), %d seeds per size "
      "(`cellplan gen-task --workpieces N --seed 1..%d`, demo cell). Two 10-workpiece plans were run first "
      "as warm-up, after the path service's roadmaps were built. Times are per Plan call: IK + filter, sequencing and path planning as "
      "the gateway reports them (sequencing = all rounds); whole workflow and time to first segment "
      "measured by the client from sending the request to receiving the summary / segment 0 "
      "(gateway-side first segment in brackets). Mean (max).\n\n",
      (std::string(quick ? " --quick" : "") + (g_no_linear ? " --no-linear" : "")).c_str(), started_here ? "started by deploy/launch.sh" : "already running", sysconf(_SC_NPROCESSORS_ONLN),
      seeds, seeds);
  std::printf(
      "| workpieces | IK + filter ms | sequencing ms | path planning ms | whole workflow ms | first segment ms "
      "| sequence motion s | path motion s | path/sequence | PARTIAL | failed |\n"
      "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  auto mm = [](const Stat& s, int d = 1) { return F(s.Mean(), d) + " (" + F(s.max, d) + ")"; };
  for (const auto& r : rows) {
    std::printf("| %d | %s | %s | %s | %s | %s [%s] | %s | %s | %s | %d/%d | %d |\n", r.wp,
                mm(r.ik).c_str(), mm(r.seq).c_str(), mm(r.path).c_str(), mm(r.whole).c_str(),
                mm(r.first).c_str(), F(r.gw_first.Mean()).c_str(), mm(r.seq_motion, 2).c_str(),
                mm(r.path_motion, 2).c_str(), F(r.ratio.Mean(), 2).c_str(), r.partial, r.runs,
                r.failed);
  }
  std::printf(
      "\nBeside the thesis (its Table for the whole workflow). Ours = mean (thesis). The times differ "
      "in hardware (its own), language (C#) and instances (its tasks, not gen-task's), so they are "
      "listed, not divided; the motion times are the same quantity on different instances.\n\n"
      "| workpieces | IK + filter ms (thesis) | sequencing ms (thesis) | path planning ms (thesis) "
      "| whole ms (thesis) | first segment ms (thesis) | sequence motion s (thesis) | path motion s "
      "(thesis) |\n|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  auto cmp = [](double ours, double thesis, int d = 1) {
    return F(ours, d) + " (" + F(thesis, d) + ")";
  };
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    const auto& t = kThesis[i];
    std::printf("| %d | %s | %s | %s | %s | %s | %s | %s |\n", r.wp, cmp(r.ik.Mean(), t.ik).c_str(),
                cmp(r.seq.Mean(), t.seq).c_str(), cmp(r.path.Mean(), t.path).c_str(),
                cmp(r.whole.Mean(), t.whole).c_str(), cmp(r.first.Mean(), t.first).c_str(),
                cmp(r.seq_motion.Mean(), t.seq_motion, 2).c_str(),
                cmp(r.path_motion.Mean(), t.path_motion, 2).c_str());
  }
  std::printf("\nTargets (issue 6): first segment <= 50 ms up to 10 workpieces, <= 100 ms at 40; "
              "40 workpieces complete <= 1.5 s.\n");
  std::fflush(stdout);
  StopProcesses();
  return 0;
}
