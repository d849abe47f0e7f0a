// The whole workflow through the real processes (gateway, IK, sequencing, path), as a cell
// controller sees it: for 5, 10, 20, 40 demo-cell workpieces x N seeds (gen-task), one Plan call
// each, timed on the client side, with the thesis's figures beside ours. Prints markdown.
//   workflow_bench [--quick] [--gateway ENDPOINT] [--seeds N]
// Without --gateway the processes are started via deploy/launch.sh (private port base and run
// directory, binaries next to this one) and stopped at exit.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "cellplan/v1/gateway.pb.h"
#include "common/config/cell_file.h"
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
  std::string error;
};

Run PlanOnce(rpc::Client& client, const config::CellFile& cell, int n, uint64_t seed) {
  v1::PlanRequest request;
  *request.mutable_robot() = cell.robot;
  *request.mutable_cell() = cell.cell;
  *request.mutable_task() = client::GenerateDemoTask({n, seed});
  request.mutable_options()->set_seed(seed);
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Whole-workflow benchmark through the real processes; prints markdown."};
  bool quick = false;
  int seeds = 0;
  std::string gateway;
  app.add_flag("--quick", quick, "3 seeds per size instead of 10");
  app.add_option("--seeds", seeds, "seeds per size (overrides --quick)")->check(CLI::Range(1, 1000));
  app.add_option("--gateway", gateway, "use this running gateway instead of starting the processes");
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
      quick ? " --quick" : "", started_here ? "started by deploy/launch.sh" : "already running", sysconf(_SC_NPROCESSORS_ONLN),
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
      "\nBeside the thesis (its Table for the whole workflow; C#, its own hardware). Ours = mean; "
      "x = thesis / ours (times: how many times faster; motion: how many times shorter).\n\n"
      "| workpieces | IK + filter ms (thesis, x) | sequencing ms (thesis, x) | path planning ms (thesis, x) "
      "| whole ms (thesis, x) | first segment ms (thesis, x) | sequence motion s (thesis, x) | path motion s "
      "(thesis, x) |\n|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  auto cmp = [](double ours, double thesis, int d = 1) {
    return F(ours, d) + " (" + F(thesis, d) + ", " + (ours > 0 ? F(thesis / ours, 2) : "-") + ")";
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
