// Path-planning benchmark on the demo cell: 200 pairs (100 random collision-free pairs, 100
// task-like tray-grasp <-> fixture-put-down pairs by IK; half of each carrying the box), warm
// roadmaps, one segment at a time (one core). Side by side: plain OMPL RRTConnect (default
// settings: OMPL's 1% motion-check resolution, default range, no simplification) with the same
// checker, timed by the same parameterisation. Prints a markdown table on stdout (progress on
// stderr).   path_bench [--quick] [--cache DIR]
//
// Random pairs: each joint uniform in [-pi, pi] (every posture has its representative there; over
// the full +-2pi box the free space falls apart into a dozen components, e.g. the upper arm
// pointing up at q1 = -pi/2 and at q1 = 3pi/2 are separated by the table, so most pairs there have
// no path at all). Even in [-pi, pi] the primitive model blocks wrist 1 in a band for every wrist 2
// angle, so a pair is kept only when both ends join the same component of an independent reference
// graph (1500 free nodes, 12 neighbours, 1 deg straight-line checks, own seed); the number of pairs
// dropped that way is printed.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <numeric>
#include <random>
#include <span>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/util/RandomNumbers.h>
#include <spdlog/spdlog.h>

#include "common/collision/collision_model.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/motion/motion_time.h"
#include "services/path/lib/dense_validator.h"
#include "services/path/lib/ompl_joint_space.h"
#include "services/path/lib/path_service.h"
#include "services/path/lib/query_world.h"
#include "services/path/lib/rrt_connect.h"
#include "services/path/lib/smoothing.h"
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

// Timing A/B on the same raw paths (the service's own planner output before smoothing): each
// pipeline smooths them for its own timing (same seed, same moves) and times the result.
// Sums over the pairs of one kind, in seconds.
struct TimingAB {
  int n = 0, detours = 0;
  double straight = 0;
  double lspb = 0;           // old: smoothing for the parabolic blends, parabolic blends
  double totg_same = 0;      // the old pipeline's smoothed paths, timed time-optimally
  double totg[3] = {0, 0, 0};  // new pipeline at max_deviation kDeviations
  double raw_totg = 0;         // the raw path, not smoothed, timed time-optimally
  double totg_x4 = 0, ms_x4 = 0;  // default timing, 4x the smoothing's move counts and budget
  double ms_lspb = 0, ms_totg = 0;  // smoothing + timing (with the blend checks)
  int stops_lspb = 0, stops_totg = 0;
  // EstimateMoves against the planned (executed) duration, over the pairs the service planned.
  int est_n = 0, est_roadmap = 0;
  double est_sum = 0, planned_sum = 0, est_abs_err = 0, est_us = 0;
};
constexpr double kDeviations[3] = {0.3, 1.0, 3.0};

double Pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

// Connected components of a k-NN graph over free configurations (straight edges checked at 1 deg),
// used only to tell which random pairs have a path at all.
class ReferenceGraph {
 public:
  ReferenceGraph(const collision::CollisionModel& model, const std::string& holding, double range,
                 int n_nodes, uint64_t seed)
      : model_(model), holding_(holding) {
    const auto& robot = model.robot();
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    while (static_cast<int>(nodes_.size()) < n_nodes) {
      Joints q;
      for (int j = 0; j < 6; ++j) {
        const double lo = std::max(robot.lower[j], -range), hi = std::min(robot.upper[j], range);
        q[j] = lo + u(rng) * (hi - lo);
      }
      if (model.IsFree(q, holding)) nodes_.push_back(q);
    }
    parent_.resize(n_nodes);
    std::iota(parent_.begin(), parent_.end(), 0);
    for (int i = 0; i < n_nodes; ++i) {
      for (int j : Nearest(nodes_[i], i)) {
        if (Find(i) != Find(j) && Free(nodes_[i], nodes_[j])) parent_[Find(i)] = Find(j);
      }
    }
  }
  // The component q joins by a straight edge to one of its nearest nodes; -1 if none.
  int ComponentOf(const Joints& q) {
    for (int j : Nearest(q, -1)) {
      if (Free(q, nodes_[j])) return Find(j);
    }
    return -1;
  }

 private:
  std::vector<int> Nearest(const Joints& q, int self) const {
    std::vector<std::pair<double, int>> d;
    for (int j = 0; j < static_cast<int>(nodes_.size()); ++j) {
      if (j != self) d.push_back({(nodes_[j] - q).norm(), j});
    }
    const size_t k = std::min<size_t>(12, d.size());
    std::partial_sort(d.begin(), d.begin() + k, d.end());
    std::vector<int> out;
    for (size_t t = 0; t < k; ++t) out.push_back(d[t].second);
    return out;
  }
  bool Free(const Joints& a, const Joints& b) const {
    const int n = static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / (M_PI / 180))) + 1;
    for (int i = 1; i < n; ++i) {
      if (!model_.IsFree(a + (b - a) * (static_cast<double>(i) / n), holding_)) return false;
    }
    return true;
  }
  int Find(int x) { return parent_[x] == x ? x : parent_[x] = Find(parent_[x]); }

  const collision::CollisionModel& model_;
  std::string holding_;
  std::vector<Joints> nodes_;
  std::vector<int> parent_;
};

// OMPL's own post-processing of a path: ompl::geometric::PathSimplifier::simplify (shortcuts,
// B-spline smoothing, vertex reduction, repeated) for `budget_s`, checking motions at our dense
// check's joint step (0.5 deg) so that what it returns is judged like our smoothing's output.
// Returns the input when OMPL reports the result invalid.
std::vector<Joints> OmplSimplify(const PlanningSpace& space, const std::vector<Joints>& path,
                                 double budget_s) {
  namespace ob = ompl::base;
  namespace og = ompl::geometric;
  auto state_space = JointStateSpace(space);
  auto si = std::make_shared<ob::SpaceInformation>(state_space);
  si->setStateValidityChecker([&space](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    Joints q;
    for (int j = 0; j < kDof; ++j) q[j] = v->values[j];
    return space.IsValid(q);
  });
  si->setStateValidityCheckingResolution(DenseCheckOptions{}.max_joint_step /
                                         state_space->getMaximumExtent());
  si->setup();
  og::PathGeometric pg(si);
  ob::ScopedState<> st(state_space);
  for (const Joints& q : path) {
    for (int j = 0; j < kDof; ++j) st[j] = q[j];
    pg.append(st.get());
  }
  og::PathSimplifier simplifier(si);
  if (!simplifier.simplify(pg, budget_s)) return path;
  std::vector<Joints> out;
  for (size_t k = 0; k < pg.getStateCount(); ++k) {
    const auto* v = pg.getState(k)->as<ob::RealVectorStateSpace::StateType>();
    Joints q;
    for (int j = 0; j < kDof; ++j) q[j] = v->values[j];
    out.push_back(q);
  }
  return out;
}

int main(int argc, char** argv) {
  // OMPL's simplifier draws from OMPL's global generator: seeded once, before any use.
  ompl::RNG::setSeed(20240611);
  bool quick = false;
  const bool verbose = std::getenv("PATH_BENCH_VERBOSE") != nullptr;
  std::string cache_dir = "/tmp/cellplan_path_bench_cache";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) quick = true;
    else if (!std::strcmp(argv[i], "--cache") && i + 1 < argc) cache_dir = argv[++i];
    else {
      std::fprintf(stderr, "usage: path_bench [--quick] [--cache DIR]\n");
      return 2;
    }
  }
  const int per_kind = quick ? 30 : 100;
  spdlog::set_level(spdlog::level::warn);  // stdout carries only the table
  const config::CellFile file = testing::LoadDemoCell();
  const kinematics::RobotModel robot = kinematics::RobotFromProto(file.robot);
  const collision::CellModel cell = collision::CellFromProto(file.cell);
  const auto model_ptr = collision::CollisionModelFromProto(file.robot, file.cell);
  const collision::CollisionModel& model = *model_ptr;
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
      for (int j = 0; j < 6; ++j) {
        const double lo = std::max(robot.lower[j], -M_PI), hi = std::min(robot.upper[j], M_PI);
        q[j] = lo + unit(rng) * (hi - lo);
      }
      if (model.IsFree(q, holding)) return q;
    }
  };
  std::fprintf(stderr, "[path_bench] reference graphs\n");
  ReferenceGraph ref_empty(model, "", M_PI, 1500, 99), ref_box(model, "box", M_PI, 1500, 99);
  int dropped = 0, dropped_task = 0;
  for (int i = 0; static_cast<int>(pairs.size()) < per_kind; ++i) {
    const std::string h = i % 2 ? "box" : "";
    ReferenceGraph& ref = h.empty() ? ref_empty : ref_box;
    const Joints a = random_free(h), b = random_free(h);
    const int ca = ref.ComponentOf(a);
    if (ca < 0 || ca != ref.ComponentOf(b)) {
      ++dropped;
      continue;
    }
    pairs.push_back({a, b, h, false});
  }
  while (static_cast<int>(pairs.size()) < 2 * per_kind) {
    const int i = static_cast<int>(pairs.size());
    const double gx = 0.25 + 0.3 * unit(rng), gy = -0.40 + 0.2 * unit(rng), yaw = M_PI * unit(rng);
    const double px = 0.30 + 0.05 * std::floor(5 * unit(rng)), py = 0.175 + 0.05 * std::floor(8 * unit(rng));
    auto g = testing::TopDownConfig(robot, model, gx, gy, 0.04, yaw, "box", testing::Home());
    if (!g) continue;
    auto p = testing::TopDownConfig(robot, model, px, py, 0.06, 0, "box", *g);
    if (!p || !model.IsFree(*g, "")) continue;
    {
      // The same rule as for random pairs: both ends in one component of the reference graph.
      ReferenceGraph& ref = i % 2 ? ref_box : ref_empty;
      const int cg = ref.ComponentOf(*g);
      if (cg < 0 || cg != ref.ComponentOf(*p)) {
        ++dropped_task;
        if (verbose) std::fprintf(stderr, "task pair dropped (component %d vs %d)\n", cg, ref.ComponentOf(*p));
        continue;
      }
    }
    // Carrying: grasp -> put-down with the box; empty: put-down -> next grasp.
    if (i % 2) pairs.push_back({*g, *p, "box", true});
    else pairs.push_back({*p, *g, "", true});
  }

  // Cold start: a fresh service without a cache gets the first task-like segments while its
  // roadmaps are still being built (answered directly or by RRTConnect).
  std::vector<double> cold_ms;
  std::map<std::string, int> cold_by;
  int cold_ok = 0;
  {
    PathServiceOptions cold_opt;
    cold_opt.cache_dir = "";
    PathService cold(cold_opt);
    for (size_t i = per_kind; i < std::min<size_t>(pairs.size(), per_kind + 10); ++i) {
      v1::PlanSegmentRequest req;
      *req.mutable_robot() = file.robot;
      *req.mutable_cell() = file.cell;
      kinematics::JointsToProto(pairs[i].a, req.mutable_segment()->mutable_start());
      kinematics::JointsToProto(pairs[i].b, req.mutable_segment()->mutable_goal());
      req.mutable_segment()->set_holding(pairs[i].holding);
      req.mutable_options()->set_time_budget_ms(1000);
      const Clock::time_point t0 = Clock::now();
      try {
        const auto resp = cold.PlanSegment(req);
        if (resp.outcome() == v1::SEGMENT_PLANNED) {
          ++cold_ok;
          cold_by[resp.segment().planner()]++;
        }
      } catch (const std::exception&) {
      }
      cold_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
  }

  PathServiceOptions opt;
  opt.cache_dir = cache_dir;
  PathService svc(opt);
  const Clock::time_point tb = Clock::now();
  for (const char* ctx : {"empty", "holding:box"}) {
    if (!svc.WaitUntilBuilt(file.robot, file.cell, ctx, std::chrono::minutes(10))) {
      std::fprintf(stderr, "roadmap %s not built\n", ctx);
      return 1;
    }
  }
  const double build_s = std::chrono::duration<double>(Clock::now() - tb).count();

  Stats ours[2], base[2], base_smoothed[2], base_ompl[2];  // [0] random, [1] task-like
  int ompl_fallbacks[2] = {0, 0};  // OMPL-simplified paths failing our dense re-check (raw kept)
  double wp_ours_smoothing[2] = {0, 0}, wp_ompl_simplifier[2] = {0, 0};  // waypoints, summed
  TimingAB ab[2];
  std::fprintf(stderr, "[path_bench] %zu pairs\n", pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Pair& p = pairs[i];
    // Every planner plans and is re-checked in the segment's own world, as the service builds it
    // (QueryWorld: the held piece may touch its support near a rest-pose end, the fingers are at
    // the release width empty-handed); the context's static space alone rejects such ends.
    v1::SegmentSpec spec;
    kinematics::JointsToProto(p.a, spec.mutable_start());
    kinematics::JointsToProto(p.b, spec.mutable_goal());
    spec.set_holding(p.holding);
    const QueryWorld world(model, spec, p.a, p.b, "segment");
    const PlanningSpace space = world.Space(space_for(p.holding));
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
        // No path is an outcome, not an exception: counted as a failure like one.
        if (resp.outcome() != v1::SEGMENT_PLANNED) throw std::runtime_error(resp.detail());
        s.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        if (verbose) {
          const auto& st = resp.segment().stats();
          std::fprintf(stderr, "%3zu %s %s plan %.1f smooth %.1f valid %.1f wp %u->%u ratio %.3f %s\n", i,
                       p.task ? "task" : "rand", p.holding.c_str(), st.plan_ms(), st.smooth_ms(),
                       st.validate_ms(), st.raw_waypoints(), st.waypoints(),
                       resp.segment().duration_s() / straight, st.tried().c_str());
        }
        std::vector<Joints> wp;
        for (const auto& w : resp.segment().waypoints()) wp.push_back(kinematics::JointsFromProto(w, "w"));
        if (verbose) {
          std::vector<Joints> raw_like = {p.a, p.b};
          std::fprintf(stderr, "    blended-estimate %.3f, rest-to-rest %.3f\n",
                       BlendedDuration(space, wp) / straight,
                       [&] { TimingOptions o; o.blend = false; o.check_blends = false;
                             return TimeParameterize(space, wp, o).duration / straight; }());
        }
        {
          v1::EstimateMovesRequest er;
          *er.mutable_robot() = file.robot;
          *er.mutable_cell() = file.cell;
          er.set_holding(p.holding);
          kinematics::JointsToProto(p.a, er.add_configs());
          kinematics::JointsToProto(p.b, er.add_configs());
          er.add_moves()->set_to(1);
          const Clock::time_point te = Clock::now();
          const auto est = svc.EstimateMoves(er);
          TimingAB& t = ab[p.task];
          t.est_us += std::chrono::duration<double, std::micro>(Clock::now() - te).count();
          ++t.est_n;
          t.est_roadmap += est.estimates(0).source() == v1::ESTIMATE_ROADMAP;
          t.est_sum += est.estimates(0).time_s();
          t.planned_sum += resp.segment().duration_s();
          t.est_abs_err += std::abs(est.estimates(0).time_s() - resp.segment().duration_s());
        }
        if (resp.segment().planner() != "direct") {
          // The same raw path through both pipelines.
          v1::PlanSegmentRequest raw_req = req;
          raw_req.mutable_options()->set_skip_smoothing(true);
          const auto raw_resp = svc.PlanSegment(raw_req);
          std::vector<Joints> raw;
          for (const auto& w : raw_resp.segment().waypoints()) raw.push_back(kinematics::JointsFromProto(w, "w"));
          TimingAB& t = ab[p.task];
          ++t.n;
          ++t.detours;
          t.straight += straight;
          auto pipeline = [&](const TimingOptions& to, double* ms, int* stops, int effort = 1) {
            const Clock::time_point t1 = Clock::now();
            SmoothingOptions so;
            so.seed = i;
            so.budget_ms = 200 * effort;
            so.max_shortcuts *= effort;
            so.max_time_moves *= effort;
            so.timing = to;
            std::vector<Joints> sm = SmoothPath(space, raw, so);
            if (!CheckPath(space, sm).valid) sm = raw;
            const Trajectory tr = TimeParameterize(space, sm, to);
            if (ms) *ms += std::chrono::duration<double, std::milli>(Clock::now() - t1).count();
            if (stops) *stops += tr.stops;
            return std::make_pair(tr.duration, sm);
          };
          TimingOptions old_to;
          old_to.method = TimingMethod::kParabolicBlends;
          const auto [d_old, sm_old] = pipeline(old_to, &t.ms_lspb, &t.stops_lspb);
          t.lspb += d_old;
          t.totg_same += TimeParameterize(space, sm_old).duration;
          for (int k = 0; k < 3; ++k) {
            TimingOptions to;
            to.max_deviation = kDeviations[k];
            const bool dflt = kDeviations[k] == TimingOptions{}.max_deviation;
            t.totg[k] += pipeline(to, dflt ? &t.ms_totg : nullptr, dflt ? &t.stops_totg : nullptr).first;
          }
          t.raw_totg += TimeParameterize(space, raw).duration;
          t.totg_x4 += pipeline(TimingOptions{}, &t.ms_x4, nullptr, 4).first;
        }
        if (CheckPath(space, wp).valid) {
          ++s.ok;
          s.planners[resp.segment().planner()]++;
          if (straight > 1e-6) {
            s.ratio_sum += resp.segment().duration_s() / straight;
            ++s.ratio_n;
          }
        }
      } catch (const std::exception& e) {
        if (verbose) std::fprintf(stderr, "%3zu FAILED %s\n", i, e.what());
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
        // Raw: OMPL's path as found, timed by our parameterisation (blends checked).
        const Trajectory t = TimeParameterize(space, r.path);
        if (straight > 1e-6) {
          s.ratio_sum += t.duration / straight;
          ++s.ratio_n;
        }
        // Smoothed: the same smoothing as ours (so the rows compare planners, not post-processing).
        Stats& ss = base_smoothed[p.task];
        SmoothingOptions so;
        so.seed = i;
        so.budget_ms = 200;
        std::vector<Joints> sm = SmoothPath(space, r.path, so);
        if (!CheckPath(space, sm).valid) sm = r.path;
        wp_ours_smoothing[p.task] += sm.size();
        ++ss.ok;
        ss.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        if (straight > 1e-6) {
          ss.ratio_sum += TimeParameterize(space, sm).duration / straight;
          ++ss.ratio_n;
        }
      }
      ++base_smoothed[p.task].n;
      if (base_smoothed[p.task].ms.size() < static_cast<size_t>(base_smoothed[p.task].n)) {
        base_smoothed[p.task].ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      }
      // The same planner with OMPL's own simplifier, given our smoothing's 200 ms budget (planning
      // again with the same seed gives the same raw path; its time is counted again).
      {
        Stats& so = base_ompl[p.task];
        ++so.n;
        const Clock::time_point t2 = Clock::now();
        RrtOptions ro;
        ro.seed = i + 1;
        ro.motion_resolution = 0;  // OMPL default, as the raw baseline
        const RrtResult r = PlanRrtConnect(space, p.a, p.b, t2 + std::chrono::seconds(1), ro);
        if (r.status == RrtStatus::kFound && CheckPath(space, r.path).valid) {
          std::vector<Joints> sm = OmplSimplify(space, r.path, 0.2);
          if (!CheckPath(space, sm).valid) {
            sm = r.path;
            ++ompl_fallbacks[p.task];
          }
          wp_ompl_simplifier[p.task] += sm.size();
          so.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t2).count());
          ++so.ok;
          if (straight > 1e-6) {
            so.ratio_sum += TimeParameterize(space, sm).duration / straight;
            ++so.ratio_n;
          }
        } else {
          so.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t2).count());
        }
      }
    }
  }

  std::printf("Demo cell, %zu pairs (half carrying), fixed seeds; warm roadmaps (build/load %.1f s); "
              "one segment at a time; budget 1000 ms per segment. Random pairs: joints uniform in "
              "[-pi, pi]; sampled pairs dropped as not in one free-space component (see "
              "path_bench.cc): %d random, %d task-like.\n\n",
              pairs.size(), build_s, dropped, dropped_task);
  std::printf("| planner | pairs | success (dense re-check) | median ms | p95 ms | max ms | exec / straight (mean) | answered by |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  // Row 0: all pairs (the issue-5 figures), then each kind.
  auto merge = [](const Stats& x, const Stats& y) {
    Stats m = x;
    m.n += y.n;
    m.ok += y.ok;
    m.ms.insert(m.ms.end(), y.ms.begin(), y.ms.end());
    m.ratio_sum += y.ratio_sum;
    m.ratio_n += y.ratio_n;
    for (const auto& [name, c] : y.planners) m.planners[name] += c;
    return m;
  };
  const Stats all_ours = merge(ours[0], ours[1]), all_base = merge(base[0], base[1]),
              all_base_smoothed = merge(base_smoothed[0], base_smoothed[1]),
              all_base_ompl = merge(base_ompl[0], base_ompl[1]);
  const char* kinds[3] = {"**all pairs**", "random (joints in [-pi, pi], connected)",
                          "task-like (tray grasp <-> fixture put-down, IK)"};
  const char* who[4] = {"cellplan-path", "OMPL RRTConnect default, raw path",
                        "OMPL RRTConnect default + our smoothing",
                        "OMPL RRTConnect default + OMPL PathSimplifier (200 ms)"};
  for (int k = 0; k < 3; ++k) {
    for (int w = 0; w < 4; ++w) {
      const Stats* pick[3][4] = {{&all_ours, &all_base, &all_base_smoothed, &all_base_ompl},
                                 {&ours[0], &base[0], &base_smoothed[0], &base_ompl[0]},
                                 {&ours[1], &base[1], &base_smoothed[1], &base_ompl[1]}};
      const Stats& s = *pick[k][w];
      std::string by;
      for (const auto& [name, c] : s.planners) by += name + ":" + std::to_string(c) + " ";
      std::printf("| %s, %s | %d | %.1f %% | %.2f | %.2f | %.2f | %.3f | %s |\n",
                  who[w], kinds[k], s.n,
                  100.0 * s.ok / std::max(1, s.n), Pct(s.ms, 0.5), Pct(s.ms, 0.95),
                  Pct(s.ms, 1.0), s.ratio_n ? s.ratio_sum / s.ratio_n : 0.0,
                  w == 0 ? by.c_str() : "-");
    }
  }
  std::printf("\nOMPL PathSimplifier::simplify(path, 0.2 s), motions checked at 0.5 deg: its "
              "output failed our dense re-check (raw path kept) on %d random and %d task-like "
              "pairs. Both smoothed baselines are timed by our time-optimal parameterisation; "
              "their times include planning and smoothing. Mean waypoints of the smoothed RRTConnect paths, "
              "random / task-like: our smoothing %.1f / %.1f, OMPL's simplifier %.1f / %.1f.\n",
              ompl_fallbacks[0], ompl_fallbacks[1],
              wp_ours_smoothing[0] / std::max(1, base_smoothed[0].ok),
              wp_ours_smoothing[1] / std::max(1, base_smoothed[1].ok),
              wp_ompl_simplifier[0] / std::max(1, base_ompl[0].ok),
              wp_ompl_simplifier[1] / std::max(1, base_ompl[1].ok));
  std::printf("\nTime parameterisation A/B on the same raw paths (every non-direct answer: the "
              "service's raw roadmap/RRTConnect path, smoothed by each pipeline for its own timing, "
              "same seed; blends checked). exec / straight = sum of durations / sum of straight "
              "joint-move times.\n\n");
  std::printf("| pairs | detours | parabolic blends (old) | time-optimal on the old smoothed paths | "
              "time-optimal, dev 0.3 rad | dev 1.0 (default) | dev 3.0 | old vs new (default) | smoothing+timing ms/path old, new | stops old, new |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (int k = 0; k < 2; ++k) {
    const TimingAB& t = ab[k];
    const double st = std::max(1e-9, t.straight);
    std::printf("| %s | %d | %.3f | %.3f | %.3f | %.3f | %.3f | %+.1f %% | %.1f, %.1f | %d, %d |\n",
                kinds[k + 1], t.detours, t.lspb / st, t.totg_same / st, t.totg[0] / st,
                t.totg[1] / st, t.totg[2] / st, 100 * (t.totg[1] / std::max(1e-9, t.lspb) - 1),
                t.ms_lspb / std::max(1, t.n), t.ms_totg / std::max(1, t.n), t.stops_lspb,
                t.stops_totg);
  }
  std::printf("\nSmoothing effort on the same raw paths, default timing (dev 1.0): exec / straight "
              "of the raw path (not smoothed), the default smoothing (60 shortcuts, 30 time-aware "
              "moves, 200 ms) and 4x that (240, 120, 800 ms).\n\n| pairs | detours | raw, timed | "
              "default smoothing | 4x smoothing | 4x vs default | ms/path default, 4x |\n"
              "|---|---|---|---|---|---|---|\n");
  for (int k = 0; k < 2; ++k) {
    const TimingAB& t = ab[k];
    const double st = std::max(1e-9, t.straight);
    std::printf("| %s | %d | %.3f | %.3f | %.3f | %+.1f %% | %.1f, %.1f |\n", kinds[k + 1], t.detours,
                t.raw_totg / st, t.totg[1] / st, t.totg_x4 / st,
                100 * (t.totg_x4 / std::max(1e-9, t.totg[1]) - 1), t.ms_totg / std::max(1, t.n),
                t.ms_x4 / std::max(1, t.n));
  }
  std::printf("\nEstimateMoves (one call per pair: links both ends, one graph search) against the "
              "planned duration of the same pairs:\n\n| pairs | n | answered by the roadmap | "
              "sum estimate / sum planned | mean abs error / mean planned | us per call |\n"
              "|---|---|---|---|---|---|\n");
  for (int k = 0; k < 2; ++k) {
    const TimingAB& t = ab[k];
    std::printf("| %s | %d | %d | %.3f | %.3f | %.0f |\n", kinds[k + 1], t.est_n, t.est_roadmap,
                t.est_sum / std::max(1e-9, t.planned_sum), t.est_abs_err / std::max(1e-9, t.planned_sum),
                t.est_us / std::max(1, t.est_n));
  }
  std::string cold_by_str;
  for (const auto& [name, c] : cold_by) cold_by_str += name + ":" + std::to_string(c) + " ";
  std::printf("\nCold start (fresh service, no cache, roadmaps building in the background): the "
              "first %zu task-like segments: %d ok, first %.1f ms, median %.1f ms, max %.1f ms; "
              "answered by %s.\n",
              cold_ms.size(), cold_ok, cold_ms.empty() ? 0.0 : cold_ms[0], Pct(cold_ms, 0.5),
              Pct(cold_ms, 1.0), cold_by_str.c_str());
  std::printf("\nTargets (issue 5, all pairs): success >= 99 %%, median <= 10 ms, p95 <= 50 ms, "
              "exec / straight <= 1.15. Times include input checks, smoothing, the dense re-check "
              "and timing; the baseline's include neither smoothing nor the re-check, and its "
              "success counts only paths that pass our dense re-check.\n");
  // The thesis (../shared/SEED.md): a segment took about 1-1.5 s to plan (PRM query + smoothing),
  // and its collision-free paths executed 1.23-1.28 x the straight joint-space sequence.
  const double median = Pct(all_ours.ms, 0.5);
  std::printf("\nBeside the thesis: it planned a segment in about 1000-1500 ms, ours median %.2f ms "
              "(x %.0f-%.0f faster); its paths took 1.23-1.28 x the straight sequence to execute, "
              "ours %.3f x.\n",
              median, 1000 / median, 1500 / median,
              all_ours.ratio_n ? all_ours.ratio_sum / all_ours.ratio_n : 0.0);
  return 0;
}
