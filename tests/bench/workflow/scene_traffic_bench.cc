// What a plan sends to the services, with scenes (robot and cell registered once per plan, named
// by hash afterwards) and without (robot and cell in every IK and path call): calls, request
// bytes, requests carrying the scene, SCENE_UNKNOWN round trips, and the time spent hashing the
// scene (every request carrying the scene is hashed by the service that gets it; with scenes the
// gateway hashes it once more per plan). Runs the gateway's RunPlan in-process over RpcBackends
// against real cellplan-ik, cellplan-seq and cellplan-path processes. Prints markdown.
// Each mode gets freshly started services (roadmaps loaded from one cache folder), so the first
// plan with scenes shows the cold case: every replica asks for the scene once.
//   scene_traffic_bench [--workpieces 40] [--plans 5] [--path-replicas 2] [--mesh-kb 0]
// --mesh-kb adds an obstacle out of the arm's reach whose binary STL is that large: cells with
// meshes are where re-sending the scene costs most.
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

// A binary STL of about `kb` KiB: small random triangles in a 0.1 m cube around `at`.
std::string RandomStl(int kb, double x, double y, double z) {
  const uint32_t n = static_cast<uint32_t>(std::max(1, kb * 1024 / 50));
  std::string out(80, '\0');
  out.append(reinterpret_cast<const char*>(&n), 4);
  uint64_t state = 12345;
  auto unit = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<float>((state >> 40) & 0xffffff) / 16777216.0f;
  };
  for (uint32_t t = 0; t < n; ++t) {
    float v[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      v[3 + 3 * k] = static_cast<float>(x) + 0.1f * unit();
      v[4 + 3 * k] = static_cast<float>(y) + 0.1f * unit();
      v[5 + 3 * k] = static_cast<float>(z) + 0.1f * unit();
    }
    out.append(reinterpret_cast<const char*>(v), sizeof v);
    out.append(2, '\0');
  }
  return out;
}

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
  int workpieces = 40, plans = 5, path_replicas = 2, mesh_kb = 0;
  app.add_option("--workpieces", workpieces)->check(CLI::Range(1, 40));
  app.add_option("--mesh-kb", mesh_kb)->check(CLI::Range(0, 60000));
  app.add_option("--plans", plans)->check(CLI::Range(1, 100));
  app.add_option("--path-replicas", path_replicas)->check(CLI::Range(1, 8));
  CLI11_PARSE(app, argc, argv);

  const std::string bin = CELLPLAN_BIN_DIR;
  config::CellFile cell = config::LoadCellFile(CELLPLAN_SOURCE_DIR "/deploy/demo/cell.yaml");
  if (mesh_kb > 0) {
    v1::Obstacle* o = cell.cell.add_obstacles();
    o->set_name("far_mesh");
    o->mutable_shape()->mutable_mesh()->set_stl(RandomStl(mesh_kb, 0, 0, 0));
    for (double m : {1.0, 0.0, 0.0, 2.5, 0.0, 1.0, 0.0, 2.5, 0.0, 0.0, 1.0, 0.5, 0.0, 0.0, 0.0, 1.0})
      o->mutable_pose()->add_m(m);
  }
  const std::string cache =
      (std::filesystem::temp_directory_path() / ("scene_traffic_" + std::to_string(getpid()))).string();
  struct Services {
    ServiceProcess ik, seq;
    std::vector<ServiceProcess> path;
  };
  const auto start = [&](bool wait_roadmaps) -> std::unique_ptr<Services> {
    auto s = std::unique_ptr<Services>(new Services{ServiceProcess::OnFreePort(bin + "/cellplan-ik"),
                                                    ServiceProcess::OnFreePort(bin + "/cellplan-seq"),
                                                    {}});
    for (int i = 0; i < path_replicas; ++i)
      s->path.push_back(ServiceProcess::OnFreePort(bin + "/cellplan-path", {"--cache-dir", cache}));
    bool up = s->ik.WaitHealthy("cellplan.v1.IkService").ok() &&
              s->seq.WaitHealthy("cellplan.v1.SequencingService").ok();
    for (auto& p : s->path) {
      up = up && p.WaitHealthy("cellplan.v1.PathService").ok() &&
           (!wait_roadmaps ||
            testing::WaitRoadmapsBuilt(p.endpoint(), cell.robot, cell.cell, std::chrono::minutes(5)));
    }
    if (!up) {
      std::fprintf(stderr, "services did not come up\n%s\n", s->ik.Log().c_str());
      return nullptr;
    }
    return s;
  };
  const auto endpoints_of = [](const Services& s) {
    gateway::RpcBackendEndpoints e{{s.ik.endpoint()}, {s.seq.endpoint()}, {}};
    for (auto& p : s.path) e.path.push_back(p.endpoint());
    return e;
  };

  if (!start(true)) return 2;  // builds the roadmap files once
  const double hash_us = HashMicros(cell);
  const size_t scene_bytes = cell.robot.ByteSizeLong() + cell.cell.ByteSizeLong();
  std::printf("Demo cell%s: robot + cell %zu bytes on the wire, CellContentHash %.1f us (median of "
              "201). %d plans of %d workpieces, seeds 1..%d, 1 IK, %d path replicas.\n\n",
              mesh_kb > 0 ? (" + a " + std::to_string(mesh_kb) + " KiB mesh obstacle").c_str() : "",
              scene_bytes, hash_us, plans, workpieces, plans, path_replicas);
  std::printf("| scenes | plan | calls | request bytes | carrying the scene | SCENE_UNKNOWN | "
              "scene hashing (us) | plan ms |\n|---|---|---|---|---|---|---|---|\n");
  for (const bool scenes : {false, true}) {
    // Fresh processes that never saw the scene; their roadmaps load from the cache files the
    // warm-up wrote at their first use.
    const std::unique_ptr<Services> services = start(false);
    if (!services) return 2;
    gateway::RpcBackends backends(endpoints_of(*services));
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
