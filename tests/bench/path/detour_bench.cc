// Blocked transfers of the demo cell, planned with and without the bump-detour search
// (bump_detour.h; PathServiceOptions::bump_candidates 0 = the roadmap answers, as before): tray
// grasp <-> fixture put-down pairs by IK at the transfer ends (5 cm above the rest poses, as with
// approach/retreat on), alternately carrying the box and empty-handed, only those whose straight
// move is blocked. Warm roadmaps, one segment at a time, both services in one process, each pair
// planned by both back to back. Prints a markdown table on stdout.
//   detour_bench [--pairs N] [--cache DIR]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>

#include <spdlog/spdlog.h>

#include "common/collision/collision_model.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/motion/motion_time.h"
#include "services/path/lib/dense_validator.h"
#include "services/path/lib/path_service.h"
#include "services/path/lib/query_world.h"
#include "tests/unit/path/demo_util.h"

using namespace cellplan;
using namespace cellplan::path;
using Clock = std::chrono::steady_clock;

namespace {

struct Side {
  double exec = 0, straight = 0;
  std::vector<double> ms, ratios;
  std::map<std::string, int> planners;
  int failed = 0;
  // The service's own EstimateMoves for the pair against what it planned.
  double est_sum = 0, est_abs_err = 0;
};

double Pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  int n_pairs = 60;
  std::string cache_dir = "/tmp/cellplan_path_bench_cache";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--pairs") && i + 1 < argc) n_pairs = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--cache") && i + 1 < argc) cache_dir = argv[++i];
    else {
      std::fprintf(stderr, "usage: detour_bench [--pairs N] [--cache DIR]\n");
      return 2;
    }
  }
  spdlog::set_level(spdlog::level::warn);
  const config::CellFile file = testing::LoadDemoCell();
  const kinematics::RobotModel robot = kinematics::RobotFromProto(file.robot);
  const auto model_ptr = collision::CollisionModelFromProto(file.robot, file.cell);
  const collision::CollisionModel& model = *model_ptr;
  PathServiceOptions on_opt;
  on_opt.cache_dir = cache_dir;
  PathServiceOptions off_opt = on_opt;
  off_opt.bump_candidates = 0;
  PathService on(on_opt), off(off_opt);
  for (PathService* svc : {&on, &off}) {
    for (const char* ctx : {"empty", "holding:box"}) {
      if (!svc->WaitUntilBuilt(file.robot, file.cell, ctx, std::chrono::minutes(10))) {
        std::fprintf(stderr, "roadmap %s not built\n", ctx);
        return 1;
      }
    }
  }
  std::mt19937_64 rng(20261220);
  std::uniform_real_distribution<double> unit(0, 1);
  Side sides[2];  // [0] off, [1] on
  // The roadmap estimate (the off service's) against what the on service plans.
  double old_est_sum = 0, old_est_abs_err = 0, on_planned_sum = 0;
  int done = 0, free_skipped = 0;
  for (int i = 0; done < n_pairs; ++i) {
    // Tray grasps anywhere on the tray (any yaw), put-downs on the 5 x 8 fixture grid.
    const double gx = 0.18 + 0.40 * unit(rng), gy = -0.48 + 0.35 * unit(rng), yaw = M_PI * unit(rng);
    const double px = 0.25 + 0.05 * std::floor(5 * unit(rng)), py = 0.22 + 0.05 * std::floor(8 * unit(rng));
    auto g = testing::TopDownConfig(robot, model, gx, gy, 0.04 + 0.05, yaw, "box", testing::Home());
    if (!g) continue;
    auto p = testing::TopDownConfig(robot, model, px, py, 0.06 + 0.05, 0, "box", *g);
    if (!p || !model.IsFree(*g, "") || !model.IsFree(*p, "")) continue;
    const bool carry = i % 2;
    const Joints a = carry ? *g : *p, b = carry ? *p : *g;
    v1::SegmentSpec spec;
    kinematics::JointsToProto(a, spec.mutable_start());
    kinematics::JointsToProto(b, spec.mutable_goal());
    spec.set_holding(carry ? "box" : "");
    {
      const QueryWorld world(model, spec, a, b, "segment");
      PlanningSpace base;
      base.lower = robot.lower;
      base.upper = robot.upper;
      const PlanningSpace space = world.Space(base);
      if (CheckMotion(space, a, b).valid) {
        ++free_skipped;
        continue;
      }
    }
    v1::PlanSegmentRequest req;
    *req.mutable_robot() = file.robot;
    *req.mutable_cell() = file.cell;
    *req.mutable_segment() = spec;
    req.mutable_options()->set_seed(i);
    req.mutable_options()->set_time_budget_ms(1000);
    const double straight = motion::MoveTime(a, b, robot.v_max, robot.a_max);
    double est_of[2] = {-1, -1}, planned_of[2] = {-1, -1};
    for (int k = 0; k < 2; ++k) {
      const int s = (k + i) % 2;  // alternate which goes first
      PathService& svc = s ? on : off;
      const Clock::time_point t0 = Clock::now();
      const auto resp = svc.PlanSegment(req);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      Side& sd = sides[s];
      if (resp.outcome() != v1::SEGMENT_PLANNED) {
        ++sd.failed;
        continue;
      }
      sd.exec += resp.segment().duration_s();
      sd.straight += straight;
      sd.ms.push_back(ms);
      sd.ratios.push_back(resp.segment().duration_s() / straight);
      sd.planners[resp.segment().planner()]++;
      v1::EstimateMovesRequest er;
      *er.mutable_robot() = file.robot;
      *er.mutable_cell() = file.cell;
      er.set_holding(spec.holding());
      kinematics::JointsToProto(a, er.add_configs());
      kinematics::JointsToProto(b, er.add_configs());
      er.add_moves()->set_to(1);
      const auto est = svc.EstimateMoves(er);
      sd.est_sum += est.estimates(0).time_s();
      est_of[s] = est.estimates(0).time_s();
      planned_of[s] = resp.segment().duration_s();
      sd.est_abs_err += std::abs(est.estimates(0).time_s() - resp.segment().duration_s());
    }
    if (est_of[0] >= 0 && planned_of[1] >= 0) {
      old_est_sum += est_of[0];
      old_est_abs_err += std::abs(est_of[0] - planned_of[1]);
      on_planned_sum += planned_of[1];
    }
    std::fprintf(stderr, "[detour_bench] %d/%d %s off %.3f on %.3f\n", done + 1, n_pairs,
                 carry ? "carry" : "empty", sides[0].ratios.back(), sides[1].ratios.back());
    ++done;
  }
  std::printf("Demo cell, %d blocked transfers at the transfer ends (%d free ones skipped), each "
              "planned by both services (1000 ms budget, warm roadmaps):\n\n"
              "| bump detours | planned | sum exec / sum straight | median exec / straight | max | "
              "plan ms median | p95 | planners | EstimateMoves: sum estimate / sum planned | mean abs "
              "error / mean planned |\n|---|---:|---:|---:|---:|---:|---:|---|---:|---:|\n",
              n_pairs, free_skipped);
  for (int s = 0; s < 2; ++s) {
    const Side& sd = sides[s];
    std::string planners;
    for (const auto& [k, v] : sd.planners) planners += (planners.empty() ? "" : ", ") + k + " " + std::to_string(v);
    std::printf("| %s | %zu/%d | %.3f | %.3f | %.3f | %.1f | %.1f | %s | %.3f | %.3f |\n",
                s ? "on (default)" : "off", sd.ms.size(), n_pairs,
                sd.straight > 0 ? sd.exec / sd.straight : 0, Pct(sd.ratios, 0.5),
                Pct(sd.ratios, 1.0), Pct(sd.ms, 0.5), Pct(sd.ms, 0.95), planners.c_str(),
                sd.exec > 0 ? sd.est_sum / sd.exec : 0, sd.exec > 0 ? sd.est_abs_err / sd.exec : 0);
  }
  std::printf("\nThe roadmap estimate (bump detours off) against the durations planned with them "
              "on: sum estimate / sum planned %.3f, mean abs error / mean planned %.3f.\n",
              on_planned_sum > 0 ? old_est_sum / on_planned_sum : 0,
              on_planned_sum > 0 ? old_est_abs_err / on_planned_sum : 0);
  return 0;
}
