// Path-planning benchmark on the demo cell: 200 pairs (100 random collision-free pairs, 100
// task-like tray-grasp <-> fixture-put-down pairs by IK; half of each carrying the box), warm
// roadmaps, one segment at a time (one core). Side by side: plain OMPL RRTConnect (default
// settings: OMPL's 1% motion-check resolution, default range, no simplification) with the same
// checker, timed by the same parameterisation. Prints a markdown table.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <span>

#include "common/collision/collision_model.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/motion/motion_time.h"
#include "services/path/lib/dense_validator.h"
#include "services/path/lib/path_service.h"
#include "services/path/lib/rrt_connect.h"
#include "services/path/lib/time_parameterization.h"
#include "tests/unit/path/demo_util.h"

using namespace cellplan;
using namespace cellplan::path;
using Clock = std::chrono::steady_clock;

struct Pair {
  Joints a, b;
  std::string holding;
  bool task;
};

struct Stats {
  int n = 0, ok = 0;
  std::vector<double> ms;
  double ratio_sum = 0;
  int ratio_n = 0;
  std::map<std::string, int> planners;
};

double Pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

int main(int argc, char** argv) {
  const config::CellFile file = testing::LoadDemoCell();
  const kinematics::RobotModel robot = kinematics::RobotFromProto(file.robot);
  const collision::CellModel cell = collision::CellFromProto(file.cell);
  const collision::CollisionModel model(robot, cell);
  auto space_for = [&](const std::string& holding) {
    PlanningSpace s;
    s.lower = robot.lower;
    s.upper = robot.upper;
    s.v_max = robot.v_max;
    s.a_max = robot.a_max;
    s.check = [&model, holding](const Joints& q) {
      const auto r = model.Check(q, holding);
      return r.in_collision ? StateCheck{false, r.body_a, r.body_b} : StateCheck{};
    };
    s.tcp = [&robot](const Joints& q) {
      return Eigen::Vector3d(kinematics::ForwardKinematics(robot, q).translation());
    };
    return s;
  };

  // Pairs, fixed seeds.
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<Pair> pairs;
  auto random_free = [&](const std::string& holding) {
    while (true) {
      Joints q;
      for (int j = 0; j < 6; ++j) q[j] = robot.lower[j] + unit(rng) * (robot.upper[j] - robot.lower[j]);
      if (model.IsFree(q, holding)) return q;
    }
  };
  for (int i = 0; i < 100; ++i) {
    const std::string h = i % 2 ? "box" : "";
    const Joints a = random_free(h);
    pairs.push_back({a, random_free(h), h, false});
  }
  while (pairs.size() < 200) {
    const int i = static_cast<int>(pairs.size());
    const double gx = 0.25 + 0.3 * unit(rng), gy = -0.40 + 0.2 * unit(rng), yaw = M_PI * unit(rng);
    const double px = 0.30 + 0.05 * std::floor(5 * unit(rng)), py = 0.175 + 0.05 * std::floor(8 * unit(rng));
    auto g = testing::TopDownConfig(robot, model, gx, gy, 0.04, yaw, "box", testing::Home());
    if (!g) continue;
    auto p = testing::TopDownConfig(robot, model, px, py, 0.06, 0, "box", *g);
    if (!p || !model.IsFree(*g, "")) continue;
    // Carrying: grasp -> put-down with the box; empty: put-down -> next grasp.
    if (i % 2) pairs.push_back({*g, *p, "box", true});
    else pairs.push_back({*p, *g, "", true});
  }

  PathServiceOptions opt;
  opt.cache_dir = argc > 1 ? argv[1] : "/tmp/cellplan_path_bench_cache";
  PathService svc(opt);
  const Clock::time_point tb = Clock::now();
  for (const char* ctx : {"empty", "holding:box"}) {
    if (!svc.WaitUntilBuilt(file.robot, file.cell, ctx, std::chrono::minutes(10))) {
      std::fprintf(stderr, "roadmap %s not built\n", ctx);
      return 1;
    }
  }
  const double build_s = std::chrono::duration<double>(Clock::now() - tb).count();

  Stats ours[2], base[2];  // [0] random, [1] task-like
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Pair& p = pairs[i];
    const PlanningSpace space = space_for(p.holding);
    const double straight = motion::MoveTime(std::span<const double>(p.a.data(), 6),
                                             std::span<const double>(p.b.data(), 6),
                                             std::span<const double>(robot.v_max.data(), 6),
                                             std::span<const double>(robot.a_max.data(), 6));
    {
      v1::PlanSegmentRequest req;
      *req.mutable_robot() = file.robot;
      *req.mutable_cell() = file.cell;
      kinematics::JointsToProto(p.a, req.mutable_segment()->mutable_start());
      kinematics::JointsToProto(p.b, req.mutable_segment()->mutable_goal());
      req.mutable_segment()->set_holding(p.holding);
      req.mutable_options()->set_seed(i);
      req.mutable_options()->set_time_budget_ms(1000);
      Stats& s = ours[p.task];
      ++s.n;
      const Clock::time_point t0 = Clock::now();
      try {
        const auto resp = svc.PlanSegment(req);
        s.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        std::vector<Joints> wp;
        for (const auto& w : resp.segment().waypoints()) wp.push_back(kinematics::JointsFromProto(w, "w"));
        if (CheckPath(space, wp).valid) {
          ++s.ok;
          s.planners[resp.segment().planner()]++;
          if (straight > 1e-6) {
            s.ratio_sum += resp.segment().duration_s() / straight;
            ++s.ratio_n;
          }
        }
      } catch (const std::exception& e) {
        s.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      }
    }
    {
      Stats& s = base[p.task];
      ++s.n;
      const Clock::time_point t0 = Clock::now();
      RrtOptions ro;
      ro.seed = i + 1;
      ro.motion_resolution = 0;  // OMPL default
      const RrtResult r = PlanRrtConnect(space, p.a, p.b, t0 + std::chrono::seconds(1), ro);
      s.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      if (r.status == RrtStatus::kFound && CheckPath(space, r.path).valid) {
        ++s.ok;
        TimingOptions to;
        to.check_blends = false;
        to.blend = false;
        const Trajectory t = TimeParameterize(space, r.path, to);
        if (straight > 1e-6) {
          s.ratio_sum += t.duration / straight;
          ++s.ratio_n;
        }
      }
    }
  }

  std::printf("Demo cell, %zu pairs, fixed seeds; warm roadmaps (build/load %.1f s); one segment at a time.\n\n",
              pairs.size(), build_s);
  std::printf("| planner | pairs | success (dense re-check) | median ms | p95 ms | max ms | exec / straight (mean) | answered by |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  const char* kinds[2] = {"random (uniform in limits)", "task-like (tray grasp <-> fixture put-down, IK)"};
  for (int k = 0; k < 2; ++k) {
    for (int w = 0; w < 2; ++w) {
      const Stats& s = w == 0 ? ours[k] : base[k];
      std::string by;
      for (const auto& [name, c] : s.planners) by += name + ":" + std::to_string(c) + " ";
      std::printf("| %s, %s | %d | %.1f %% | %.2f | %.2f | %.2f | %.3f | %s |\n",
                  w == 0 ? "cellplan-path" : "OMPL RRTConnect default", kinds[k], s.n,
                  100.0 * s.ok / std::max(1, s.n), Pct(s.ms, 0.5), Pct(s.ms, 0.95),
                  Pct(s.ms, 1.0), s.ratio_n ? s.ratio_sum / s.ratio_n : 0.0,
                  w == 0 ? by.c_str() : "-");
    }
  }
  return 0;
}
