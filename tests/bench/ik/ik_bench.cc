// IK benchmarks: the raw closed form (all 8 solutions of one pose) and SolveIk with the 2pi
// expansion and FK checks. Targets (issue 3): all solutions of one pose <= 2 us on one core.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/kinematics/robot_model.h"

namespace cellplan::kinematics {
namespace {

// Reachable flange poses from random configurations (fixed seed).
std::vector<Eigen::Isometry3d> RandomFlangePoses(const RobotModel& robot, int n) {
  std::mt19937_64 rng(42);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < n; ++i) {
    Joints q;
    for (int j = 0; j < kDof; ++j) {
      q[j] = std::uniform_real_distribution<double>(robot.lower[j], robot.upper[j])(rng);
    }
    poses.push_back(FlangeInBase(robot, q));
  }
  return poses;
}

void BM_ClosedFormIk_AllSolutions(benchmark::State& state) {
  const RobotModel robot = MakePresetRobot("ur5");
  const auto poses = RandomFlangePoses(robot, 1024);
  std::array<Joints, 8> sols;
  std::array<int, 8> branches;
  size_t i = 0;
  int64_t total = 0;
  for (auto _ : state) {
    const int n = ClosedFormIk(robot, poses[i++ & 1023], &sols, &branches);
    total += n;
    benchmark::DoNotOptimize(sols);
  }
  state.counters["solutions/pose"] = static_cast<double>(total) / state.iterations();
}
BENCHMARK(BM_ClosedFormIk_AllSolutions);

void BM_SolveIk_WithExpansionAndFkCheck(benchmark::State& state) {
  RobotModel robot = MakePresetRobot("ur5");
  robot.tcp_offset_z = 0.15;
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& f : RandomFlangePoses(robot, 1024)) {
    poses.push_back(f * Eigen::Translation3d(0, 0, robot.tcp_offset_z));
  }
  size_t i = 0;
  int64_t total = 0;
  for (auto _ : state) {
    const IkResult r = SolveIk(robot, poses[i++ & 1023]);
    total += static_cast<int64_t>(r.solutions.size());
    benchmark::DoNotOptimize(r);
  }
  state.counters["solutions/pose"] = static_cast<double>(total) / state.iterations();
}
BENCHMARK(BM_SolveIk_WithExpansionAndFkCheck);

void BM_ForwardKinematics(benchmark::State& state) {
  const RobotModel robot = MakePresetRobot("ur5");
  Joints q = (Joints() << 0.3, -1.2, 1.1, -0.4, 0.9, 0.2).finished();
  for (auto _ : state) {
    q[0] += 1e-9;
    benchmark::DoNotOptimize(ForwardKinematics(robot, q));
  }
}
BENCHMARK(BM_ForwardKinematics);

}  // namespace
}  // namespace cellplan::kinematics

BENCHMARK_MAIN();
