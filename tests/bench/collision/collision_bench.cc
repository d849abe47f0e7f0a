// One collision check of a configuration: the primitive UR5 against the demo cell
// (tests/data/cells/demo_capsules.yaml), the real UR5 models side by side (deploy/demo/cell.yaml), and the primitive UR5 against an
// STL-mesh cell of ~10k triangles (a procedurally bumped terrain, written to a temp STL file and
// loaded by the real loader).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/kinematics/robot_proto.h"

namespace cellplan::collision {
namespace {

using kinematics::Joints;

// The demo cell with the primitive (capsule) UR5, as these benchmarks have always measured it.
config::CellFile Demo() {
  return config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/tests/data/cells/demo_capsules.yaml");
}

std::vector<Joints> RandomConfigs(int n) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  std::vector<Joints> qs(n);
  for (auto& q : qs) {
    for (int j = 0; j < 6; ++j) q[j] = u(rng);
  }
  return qs;
}

// A 71 x 71 grid terrain (9800 triangles) over 1.6 x 1.6 m, gently bumped below z = 0, plus a
// 0.3 m dome of bumps near the tray: the arm is always near the mesh, so the BVH is exercised.
std::string TerrainStl(int* triangles) {
  const int n = 71;
  const double size = 1.6;
  auto height = [](double x, double y) {
    return -0.01 + 0.008 * std::sin(7 * x) * std::cos(5 * y) +
           0.25 * std::exp(-((x - 0.45) * (x - 0.45) + (y + 0.35) * (y + 0.35)) / 0.01);
  };
  std::vector<std::array<float, 3>> v;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x = -0.6 + size * i / (n - 1), y = -0.8 + size * j / (n - 1);
      v.push_back({float(x), float(y), float(height(x, y))});
    }
  }
  std::string s(80, ' ');
  const uint32_t count = 2 * (n - 1) * (n - 1);
  *triangles = static_cast<int>(count);
  s.append(reinterpret_cast<const char*>(&count), 4);
  auto tri = [&](int a, int b, int c) {
    float f[12] = {0, 0, 1};
    for (int k = 0; k < 3; ++k) {
      const auto& p = v[k == 0 ? a : k == 1 ? b : c];
      for (int d = 0; d < 3; ++d) f[3 + 3 * k + d] = p[d];
    }
    s.append(reinterpret_cast<const char*>(f), sizeof(f));
    s.append(2, '\0');
  };
  for (int i = 0; i + 1 < n; ++i) {
    for (int j = 0; j + 1 < n; ++j) {
      const int a = i * n + j, b = (i + 1) * n + j, c = (i + 1) * n + j + 1, d = i * n + j + 1;
      tri(a, b, c);
      tri(a, c, d);
    }
  }
  return s;
}

void BM_DemoCheck(benchmark::State& state, const char* holding) {
  const config::CellFile file = Demo();
  const auto model_ptr = CollisionModelFromProto(file.robot, file.cell);
  const CollisionModel& model = *model_ptr;
  const auto qs = RandomConfigs(4096);
  size_t i = 0, hits = 0;
  for (auto _ : state) {
    const CollisionResult r = model.Check(qs[i++ & 4095], holding);
    hits += r.in_collision;
    benchmark::DoNotOptimize(r);
  }
  state.counters["colliding_frac"] = double(hits) / double(state.iterations());
}
BENCHMARK_CAPTURE(BM_DemoCheck, empty, "")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DemoCheck, holding_box, "box")->Unit(benchmark::kMicrosecond);

// Only collision-free configurations: no early exit, every pair's broad phase runs.
void BM_DemoCheckFree(benchmark::State& state) {
  const config::CellFile file = Demo();
  const auto model_ptr = CollisionModelFromProto(file.robot, file.cell);
  const CollisionModel& model = *model_ptr;
  std::vector<Joints> free;
  for (const Joints& q : RandomConfigs(20000)) {
    if (model.IsFree(q)) free.push_back(q);
    if (free.size() == 1024) break;
  }
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(model.Check(free[i++ % free.size()]));
}
BENCHMARK(BM_DemoCheckFree)->Unit(benchmark::kMicrosecond);

void BM_MeshCellCheck(benchmark::State& state, bool free_only) {
  int triangles = 0;
  const std::string path =
      (std::filesystem::temp_directory_path() / "cellplan_bench_terrain.stl").string();
  std::ofstream(path, std::ios::binary) << TerrainStl(&triangles);
  config::CellFile file = Demo();
  file.cell.clear_obstacles();
  file.cell.clear_allowed_collisions();
  auto* o = file.cell.add_obstacles();
  o->set_name("terrain");
  o->mutable_shape()->mutable_mesh()->set_stl(TerrainStl(&triangles));
  auto* allowed = file.cell.add_allowed_collisions();
  allowed->set_a("base");
  allowed->set_b("terrain");
  // The primitive (capsule) UR5 against the mesh cell.
  v1::RobotModel robot;
  robot.set_preset("ur5");
  robot.set_tcp_offset_z(file.robot.tcp_offset_z());
  const auto model_ptr = CollisionModelFromProto(robot, file.cell);
  const CollisionModel& model = *model_ptr;
  std::filesystem::remove(path);
  std::vector<Joints> qs;
  for (const Joints& q : RandomConfigs(20000)) {
    if (!free_only || model.IsFree(q)) qs.push_back(q);
    if (qs.size() == 1024) break;
  }
  size_t i = 0, hits = 0;
  for (auto _ : state) {
    const CollisionResult r = model.Check(qs[i++ % qs.size()]);
    hits += r.in_collision;
    benchmark::DoNotOptimize(r);
  }
  state.counters["triangles"] = triangles;
  state.counters["colliding_frac"] = double(hits) / double(state.iterations());
}
BENCHMARK_CAPTURE(BM_MeshCellCheck, random, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_MeshCellCheck, free_only, true)->Unit(benchmark::kMicrosecond);

// One check per configuration of the demo cell, the same configurations for each robot model:
// the capsules (tests/data/cells/demo_capsules.yaml), the real UR5's pinned covering spheres alone
// (deploy/demo/cell.yaml, collision_check: spheres, the default), the spheres confirmed on
// the exact meshes (collision_check: exact), and the exact meshes alone (the same cell with the
// spheres stripped: FCL BVH mesh-mesh and the own BVH for primitives). `free_only`: the configurations the
// exact meshes find free (no early exit: every pair runs), else 4096 random ones.
enum class ArmModel { kCapsules, kSpheres, kSpheresThenExact, kExactMesh };
std::unique_ptr<CollisionModel> ArmModelFor(ArmModel kind) {
  const std::string dir = std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/";
  switch (kind) {
    case ArmModel::kCapsules: {
      const config::CellFile f = config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) +
                                                      "/tests/data/cells/demo_capsules.yaml");
      return CollisionModelFromProto(f.robot, f.cell);
    }
    case ArmModel::kSpheres:
    case ArmModel::kSpheresThenExact: {
      config::CellFile f = config::LoadCellFile(dir + "cell.yaml");
      f.robot.set_collision_check(kind == ArmModel::kSpheres ? v1::COLLISION_CHECK_SPHERES
                                                             : v1::COLLISION_CHECK_EXACT);
      return CollisionModelFromProto(f.robot, f.cell);
    }
    case ArmModel::kExactMesh: {
      config::CellFile f = config::LoadCellFile(dir + "cell.yaml");
      for (auto& link : *f.robot.mutable_links()) {
        for (auto& shape : *link.mutable_collision()) shape.clear_spheres();
      }
      return CollisionModelFromProto(f.robot, f.cell);
    }
  }
  return nullptr;
}

const std::vector<Joints>& ArmConfigs(bool free_only) {
  static const std::vector<Joints> random = RandomConfigs(4096);
  static const std::vector<Joints> free = [] {
    const auto exact = ArmModelFor(ArmModel::kExactMesh);
    std::vector<Joints> out;
    for (const Joints& q : RandomConfigs(20000)) {
      if (exact->IsFree(q)) out.push_back(q);
      if (out.size() == 512) break;
    }
    return out;
  }();
  return free_only ? free : random;
}

void BM_ArmModelCheck(benchmark::State& state, ArmModel kind, bool free_only) {
  const auto model = ArmModelFor(kind);
  const std::vector<Joints>& qs = ArmConfigs(free_only);
  size_t i = 0, hits = 0;
  for (auto _ : state) {
    const CollisionResult r = model->Check(qs[i++ % qs.size()]);
    hits += r.in_collision;
    benchmark::DoNotOptimize(r);
  }
  state.counters["configs"] = double(qs.size());
  state.counters["colliding_frac"] = double(hits) / double(state.iterations());
}
BENCHMARK_CAPTURE(BM_ArmModelCheck, capsules_random, ArmModel::kCapsules, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ArmModelCheck, spheres_random, ArmModel::kSpheres, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ArmModelCheck, spheres_then_exact_random, ArmModel::kSpheresThenExact, false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ArmModelCheck, exact_mesh_random, ArmModel::kExactMesh, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ArmModelCheck, capsules_free, ArmModel::kCapsules, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ArmModelCheck, spheres_free, ArmModel::kSpheres, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ArmModelCheck, spheres_then_exact_free, ArmModel::kSpheresThenExact, true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ArmModelCheck, exact_mesh_free, ArmModel::kExactMesh, true)->Unit(benchmark::kMicrosecond);

// Along edges, as the planner checks them: straight joint-space lines between consecutive
// exact-free configurations, a state every 0.01 rad (largest joint step), every state checked.
void BM_ArmModelEdge(benchmark::State& state, ArmModel kind) {
  const auto model = ArmModelFor(kind);
  const std::vector<Joints>& ends = ArmConfigs(true);
  std::vector<Joints> states;
  for (size_t k = 0; k + 1 < ends.size() && k < 32; ++k) {
    const int n = std::max(1, int(std::ceil((ends[k + 1] - ends[k]).cwiseAbs().maxCoeff() / 0.01)));
    for (int i = 0; i <= n; ++i) states.push_back(ends[k] + (ends[k + 1] - ends[k]) * (double(i) / n));
  }
  size_t i = 0, hits = 0;
  for (auto _ : state) {
    const CollisionResult r = model->Check(states[i++ % states.size()]);
    hits += r.in_collision;
    benchmark::DoNotOptimize(r);
  }
  state.counters["states"] = double(states.size());
  state.counters["colliding_frac"] = double(hits) / double(state.iterations());
}
BENCHMARK_CAPTURE(BM_ArmModelEdge, capsules, ArmModel::kCapsules)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ArmModelEdge, spheres, ArmModel::kSpheres)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ArmModelEdge, exact_mesh, ArmModel::kExactMesh)->Unit(benchmark::kMicrosecond);

// The batched entry point over the free configurations (one call per 64 configurations, spheres).
void BM_ArmModelFirstCollision(benchmark::State& state) {
  const auto model = ArmModelFor(ArmModel::kSpheres);
  const std::vector<Joints>& qs = ArmConfigs(true);
  const size_t batch = std::min<size_t>(64, qs.size());
  size_t at = 0;
  for (auto _ : state) {
    if (at + batch > qs.size()) at = 0;
    benchmark::DoNotOptimize(model->FirstCollision(std::span<const Joints>(qs.data() + at, batch)));
    at += batch;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * batch));
}
BENCHMARK(BM_ArmModelFirstCollision)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace cellplan::collision

BENCHMARK_MAIN();
