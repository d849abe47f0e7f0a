// What a plan sends to the services, with scenes (robot and cell registered once per plan, named
// by hash afterwards) and without (robot and cell in every IK and path call): calls, request
// bytes, requests carrying the scene, SCENE_UNKNOWN round trips, and the time spent hashing the
// scene (every request carrying the scene is hashed by the service that gets it; with scenes the
// gateway hashes it once more per plan). Runs the gateway's RunPlan in-process over RpcBackends
// against real cellplan-ik, cellplan-seq and cellplan-path processes. Prints markdown.
//   scene_traffic_bench [--workpieces 40] [--plans 5] [--path-replicas 2]
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/config/cell_file.h"
#include "gateway/client/gen_task.h"
#include "gateway/plan_orchestrator.h"
#include "gateway/rpc_backends.h"
#include "tests/support/roadmap_wait.h"
#include "tests/support/service_process.h"

namespace {

using namespace cellplan;
using Clock = std::chrono::steady_clock;
using testing::ServiceProcess;

double HashMicros(const config::CellFile& cell) {
  std::vector<double> us;
  for (int i = 0; i < 201; ++i) {
    const auto t0 = Clock::now();
    const std::string h = config::CellContentHash(cell.robot, cell.cell);
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    if (h.empty()) return -1;  // keeps the call from being optimised away
  }
  std::nth_element(us.begin(), us.begin() + 100, us.end());
  return us[100];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bytes sent and hashing per plan, with and without scenes"};
  int workpieces = 40, plans = 5, path_replicas = 2;
  app.add_option("--workpieces", workpieces)->check(CLI::Range(1, 40));
  app.add_option("--plans", plans)->check(CLI::Range(1, 100));
  app.add_option("--path-replicas", path_replicas)->check(CLI::Range(1, 8));
  CLI11_PARSE(app, argc, argv);

  const std::string bin = CELLPLAN_BIN_DIR;
  const config::CellFile cell = config::LoadCellFile(CELLPLAN_SOURCE_DIR "/deploy/demo/cell.yaml");
  const std::string cache =
      (std::filesystem::temp_directory_path() / ("scene_traffic_" + std::to_string(getpid()))).string();
  ServiceProcess ik = ServiceProcess::OnFreePort(bin + "/cellplan-ik");
  ServiceProcess seq = ServiceProcess::OnFreePort(bin + "/cellplan-seq");
  std::vector<ServiceProcess> path;
  for (int i = 0; i < path_replicas; ++i)
    path.push_back(ServiceProcess::OnFreePort(bin + "/cellplan-path", {"--cache-dir", cache}));
  bool up = ik.WaitHealthy("cellplan.v1.IkService").ok() &&
            seq.WaitHealthy("cellplan.v1.SequencingService").ok();
  for (auto& p : path) {
    up = up && p.WaitHealthy("cellplan.v1.PathService").ok() &&
         testing::WaitRoadmapsBuilt(p.endpoint(), cell.robot, cell.cell, std::chrono::minutes(5));
  }
  if (!up) {
    std::fprintf(stderr, "services did not come up\n%s\n", ik.Log().c_str());
    return 2;
  }
  gateway::RpcBackendEndpoints endpoints{{ik.endpoint()}, {seq.endpoint()}, {}};
  for (auto& p : path) endpoints.path.push_back(p.endpoint());

  const double hash_us = HashMicros(cell);
  const size_t scene_bytes = cell.robot.ByteSizeLong() + cell.cell.ByteSizeLong();
  std::printf("Demo cell: robot + cell %zu bytes on the wire, CellContentHash %.1f us (median of "
              "201). %d plans of %d workpieces, seeds 1..%d, 1 IK, %d path replicas.\n\n",
              scene_bytes, hash_us, plans, workpieces, plans, path_replicas);
  std::printf("| scenes | plan | calls | request bytes | carrying the scene | SCENE_UNKNOWN | "
              "scene hashing (us) | plan ms |\n|---|---|---|---|---|---|---|---|\n");
  for (const bool scenes : {false, true}) {
    // Fresh services' caches cannot be had without restarting them; what a service knows only
    // matters with scenes, and the first plan with scenes shows the cold case.
    gateway::RpcBackends backends(endpoints);
    gateway::OrchestratorOptions options;
    options.scenes = scenes;
    uint64_t total_bytes = 0;
    for (int k = 1; k <= plans; ++k) {
      v1::PlanRequest request;
      *request.mutable_robot() = cell.robot;
      *request.mutable_cell() = cell.cell;
      *request.mutable_task() = client::GenerateDemoTask({workpieces, static_cast<uint64_t>(k)});
      request.mutable_options()->set_seed(k);
      const gateway::BackendTraffic before = backends.traffic();
      const auto t0 = Clock::now();
      const Status s = gateway::RunPlan(request, Clock::now() + std::chrono::seconds(120), backends,
                                        [](const v1::PlanEvent&) {}, options);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      const gateway::BackendTraffic after = backends.traffic();
      if (!s.ok()) std::fprintf(stderr, "plan %d: %s\n", k, s.ToString().c_str());
      const uint64_t carrying = after.scene_requests - before.scene_requests;
      const double hashing = (carrying + (scenes ? 1 : 0)) * hash_us;
      total_bytes += after.request_bytes - before.request_bytes;
      std::printf("| %s | %d | %llu | %llu | %llu | %llu | %.0f | %.0f |\n", scenes ? "on" : "off", k,
                  static_cast<unsigned long long>(after.calls - before.calls),
                  static_cast<unsigned long long>(after.request_bytes - before.request_bytes),
                  static_cast<unsigned long long>(carrying),
                  static_cast<unsigned long long>(after.scene_unknown - before.scene_unknown),
                  hashing, ms);
    }
    std::printf("| %s | mean | | %.0f | | | | |\n", scenes ? "on" : "off",
                static_cast<double>(total_bytes) / plans);
  }
  std::filesystem::remove_all(cache);
  return 0;
}
