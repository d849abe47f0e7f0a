#include "services/path/lib/segment_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <span>
#include <sstream>

#include "common/limits/budget_check.h"
#include "common/motion/motion_time.h"
#include "common/status/status.h"
#include "services/path/lib/bump_detour.h"
#include "services/path/lib/dense_validator.h"
#include "services/path/lib/rrt_connect.h"
#include "services/path/lib/smoothing.h"

namespace cellplan::path {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

void CheckEnd(const PlanningSpace& space, const Joints& q, const std::string& field,
              const char* which) {
  for (int j = 0; j < kDof; ++j) {
    if (!std::isfinite(q[j])) {
      ThrowInvalidArgument(field + ".q[" + std::to_string(j) + "]", std::string(which) +
                           " joint " + std::to_string(j) + " is not finite");
    }
    if (q[j] < space.lower[j] || q[j] > space.upper[j]) {
      std::ostringstream msg;
      msg << which << " joint " << j << " = " << q[j] << " rad is outside its limits ["
          << space.lower[j] << ", " << space.upper[j] << "]";
      ThrowInvalidArgument(field + ".q[" + std::to_string(j) + "]", msg.str());
    }
  }
}

// Empty when free, else why not.
std::string InCollision(const PlanningSpace& space, const Joints& q, const char* which) {
  const StateCheck c = space.check(q);
  if (c.valid) return "";
  return std::string(which) + " configuration is in collision: " + c.body_a + " touches " + c.body_b;
}

std::string FormatMs(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", ms);
  return buf;
}

void ThrowIfCancelled(const SegmentRequest& request) {
  if (request.cancel && request.cancel->load()) {
    throw StatusError(Status{StatusCode::kCancelled, "cancelled by the caller", request.field});
  }
}

std::string Blocked(const MotionCheck& m) {
  return "blocked(" + m.failure.body_a + "/" + m.failure.body_b + ")";
}

// t + ms without integer overflow: the budget was checked by the caller (finite, within
// limits::kMaxBudgetMs), but the fallback share and direct callers still go through here.
Clock::time_point After(Clock::time_point t, double ms) {
  const double capped = std::clamp(std::isfinite(ms) ? ms : 0.0, 0.0, limits::kMaxBudgetMs);
  return t + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(capped));
}

}  // namespace

SegmentResult PlanOneSegment(const PlanningSpace& space, const Roadmap* roadmap,
                             const SegmentRequest& request, const QuerySpaces* world) {
  const Clock::time_point t_begin = Clock::now();
  const double budget =
      limits::BudgetMsOrDefault(request.time_budget_ms, kDefaultBudgetMs, request.field + ".time_budget_ms");
  Clock::time_point deadline = After(t_begin, budget);
  CheckEnd(space, request.start, request.field + ".start", "start");
  CheckEnd(space, request.goal, request.field + ".goal", "goal");
  SegmentResult out;
  for (const auto& [q, which] : {std::pair{&request.start, "start"}, std::pair{&request.goal, "goal"}}) {
    std::string why = InCollision(space, *q, which);
    if (!why.empty()) {
      out.outcome = SegmentOutcome::kStartOrGoalInvalid;
      out.detail = std::move(why);
      out.field = request.field + "." + which;
      out.plan_ms = MsSince(t_begin);
      return out;
    }
  }
  const DenseCheckOptions dense;
  std::vector<std::string> tried;
  bool cut_short = false;  // see SegmentRequest::disconnected_fallback_ms

  // 1. The straight joint-space segment: the fastest move whenever it is free.
  const MotionCheck direct = CheckMotion(space, request.start, request.goal, dense);
  if (direct.valid) {
    out.planner = "direct";
    out.raw_path = {request.start, request.goal};
    tried.push_back("direct:ok");
  } else {
    tried.push_back("direct:" + Blocked(direct));
  }
  ThrowIfCancelled(request);
  // 2. The straight move with a bump (bump_detour.h): a blocked move is usually passed by moving
  //    the joints that are not the slowest out of the way and back, at almost no cost in time.
  //    Bounded by its candidate counts, like the smoothing; the segment's budget, in this
  //    thread's CPU time, is only a safety net: a wall-clock one is hit under load and makes the
  //    same request give another path.
  BumpDetour bump;
  if (out.planner.empty() && request.bump_candidates > 0) {
    BumpDetourOptions bo;
    bo.seed = request.seed;
    bo.max_candidates = request.bump_candidates;
    bo.dense = dense;
    bo.timing = request.timing;
    bump = FindBumpDetour(space, request.start, request.goal, bo,
                          concurrency::ThreadCpuClock::now() +
                              std::chrono::microseconds(static_cast<int64_t>(budget * 1000)));
    if (!bump.path.empty() && bump.duration <= kBumpAcceptRatio * bump.straight) {
      out.planner = "bump";
      out.raw_path = bump.path;
      tried.push_back("bump:ok");
    } else {
      tried.push_back(bump.path.empty() ? "bump:none" : "bump:slow");
    }
  }
  ThrowIfCancelled(request);
  // 3. The roadmap (lazy A*), given at most half the budget so the fallback keeps its share.
  if (out.planner.empty() && roadmap) {
    const Clock::time_point rm_deadline = Clock::now() + (deadline - Clock::now()) / 2;
    const RoadmapQueryResult q =
        world ? roadmap->Query(*world->roadmap_space, request.start, request.goal, rm_deadline,
                               &world->overlay)
              : roadmap->Query(space, request.start, request.goal, rm_deadline);
    if (q.status == RoadmapQueryStatus::kFound) {
      out.planner = "roadmap";
      out.raw_path = q.path;
      tried.push_back("roadmap:ok");
    } else {
      tried.push_back(q.status == RoadmapQueryStatus::kTimeout ? "roadmap:timeout"
                      : q.endpoint_unlinked                    ? "roadmap:unlinked"
                                                               : "roadmap:disconnected");
      if (q.status == RoadmapQueryStatus::kDisconnected && !q.endpoint_unlinked &&
          roadmap->Complete()) {
        cut_short = true;
        deadline = std::min(deadline, After(Clock::now(), request.disconnected_fallback_ms));
      }
    }
  } else if (out.planner.empty()) {
    tried.push_back("roadmap:not-ready");
  }
  // No roadmap path: a slower bump detour rather than RRTConnect's random one.
  if (out.planner.empty() && !bump.path.empty()) {
    out.planner = "bump";
    out.raw_path = bump.path;
    tried.push_back("bump:taken");
  }
  // 4. RRTConnect within the rest of the budget; its OMPL motion check is coarser than ours, so a
  //    path that fails our dense check is discarded and the planner runs again with another seed.
  for (int attempt = 0; out.planner.empty() && Clock::now() < deadline; ++attempt) {
    ThrowIfCancelled(request);
    RrtOptions ro;
    ro.seed = request.seed * 7919 + attempt + 1;
    ro.cancel = request.cancel;
    RrtResult r = PlanRrtConnect(space, request.start, request.goal, deadline, ro);
    if (r.status != RrtStatus::kFound) {
      tried.push_back("rrtconnect:timeout");
      break;
    }
    const MotionCheck mc = CheckPath(space, r.path, dense);
    if (mc.valid) {
      out.planner = "rrtconnect";
      out.raw_path = std::move(r.path);
      tried.push_back("rrtconnect:ok");
    } else {
      tried.push_back("rrtconnect:rejected-by-dense-check");
    }
  }
  ThrowIfCancelled(request);  // RRTConnect's "nothing found" may only mean it was stopped
  std::string tried_str;
  for (const std::string& t : tried) tried_str += (tried_str.empty() ? "" : ",") + t;
  out.tried = tried_str;
  out.plan_ms = MsSince(t_begin);
  if (out.planner.empty()) {
    out.outcome = cut_short ? SegmentOutcome::kDisconnected : SegmentOutcome::kNoPathInBudget;
    out.detail = (cut_short ? "no path: the complete roadmap has none and RRTConnect found none in " +
                                  std::to_string(static_cast<int>(request.disconnected_fallback_ms)) +
                                  " ms"
                            : "no path within " + FormatMs(budget) + " ms") +
                 "; tried " + tried_str;
    return out;
  }

  // Smoothing is bounded by its move counts, typically 5-25 ms; the budget is only a safety net,
  // in the thread's CPU time: a wall-clock one was hit under load (the real UR5's checks at a load
  // of 8-15) and made the same request give another path. Not counted against the planning
  // budget's fallback share.
  Clock::time_point t = Clock::now();
  std::vector<Joints> smoothed = out.raw_path;
  // A bump detour is already time-optimised by its own search.
  if (!request.skip_smoothing && smoothed.size() > 2 && out.planner != "bump") {
    SmoothingOptions so;
    so.seed = request.seed;
    so.timing = request.timing;
    so.budget_ms = std::clamp(budget - out.plan_ms, 5.0, 200.0);  // within the request's budget
    smoothed = SmoothPath(space, std::move(smoothed), so);
  }
  out.smooth_ms = MsSince(t);

  // The independent re-check of the final polyline; the raw path is the fallback.
  t = Clock::now();
  smoothed.front() = request.start;
  smoothed.back() = request.goal;
  // FindBumpDetour's answer passed this very check already.
  if ((smoothed.size() > 2 || out.planner != "direct") && out.planner != "bump") {
    if (!CheckPath(space, smoothed, dense).valid) {
      smoothed = out.raw_path;
      if (!CheckPath(space, smoothed, dense).valid) {
        throw StatusError(Status{StatusCode::kInternal,
                                 "planned path failed the dense re-check; tried " + tried_str,
                                 request.field});
      }
    }
  }
  out.waypoints = std::move(smoothed);
  out.trajectory = TimeParameterize(space, out.waypoints, request.timing);
  // A slower bump detour (not taken above) still wins when the other planner's path is slower.
  if (out.planner != "bump" && !bump.path.empty() && bump.duration < out.trajectory.duration) {
    Trajectory tb = TimeParameterize(space, bump.path, request.timing);
    if (tb.duration < out.trajectory.duration) {
      out.planner = "bump";
      out.raw_path = bump.path;
      out.waypoints = bump.path;
      out.trajectory = std::move(tb);
      out.tried += ",bump:faster";
    }
  }
  out.validate_ms = MsSince(t);
  for (size_t i = 0; i + 1 < out.waypoints.size(); ++i) {
    out.path_length_rad += (out.waypoints[i + 1] - out.waypoints[i]).norm();
  }
  out.straight_duration_s =
      motion::MoveTime(request.start, request.goal, space.v_max, space.a_max);
  return out;
}

}  // namespace cellplan::path
