#pragma once
// One segment, end to end: input checks, the direct joint-space segment, a bump detour of it, the
// roadmap, RRTConnect as fallback, smoothing, the independent dense re-check, timing. Socket-free;
// the service wraps it.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "services/path/lib/planning_space.h"
#include "services/path/lib/roadmap.h"
#include "services/path/lib/time_parameterization.h"

namespace cellplan::path {

struct SegmentRequest {
  Joints start = Joints::Zero();
  Joints goal = Joints::Zero();
  double time_budget_ms = 0;  // 0 = kDefaultBudgetMs
  uint64_t seed = 0;
  bool skip_smoothing = false;
  // Offsets the bump-detour search (bump_detour.h) may draw for a blocked straight move; 0 turns
  // it off (the roadmap, then RRTConnect, as before).
  int bump_candidates = 120;
  // RRTConnect's share when a complete roadmap (every edge checked) has no path although start
  // and goal both link to it: they then almost always lie in separate parts of the free space
  // (an end that links to no roadmap node keeps the whole budget), and the caller is better served
  // by an early "no path" than by the whole budget spent on a search that cannot succeed.
  double disconnected_fallback_ms = 100;
  TimingOptions timing;  // how the path is timed, and what smoothing minimises
  std::string field = "segment";  // prefix of error fields: "segment.start", "segments[2].goal"
  // Raised: the caller gave up; planning stops and StatusError CANCELLED is thrown.
  const std::atomic<bool>* cancel = nullptr;
};

inline constexpr double kDefaultBudgetMs = 2000;
// A bump detour within this factor of the straight move's duration is taken without asking the
// roadmap (whose smoothed paths took 1.17-1.21 x on the demo cell's blocked transfers, and
// 100-270 ms to plan and smooth under load); a slower one is kept only if it beats the roadmap's
// timed path. Measured in the workflow A/B (REPORT.md "Bump detours").
inline constexpr double kBumpAcceptRatio = 1.10;

// What became of the segment (v1::SegmentOutcome): planning outcomes are values, not exceptions.
enum class SegmentOutcome {
  kPlanned,
  kNoPathInBudget,     // nothing found before the budget ran out; more budget may find one
  kDisconnected,       // the complete roadmap has no path and RRTConnect's short share found none
  kStartOrGoalInvalid  // an end is in collision (`field` names it, `detail` the bodies)
};

struct SegmentResult {
  SegmentOutcome outcome = SegmentOutcome::kPlanned;
  std::string detail;  // unless planned: why, and what was tried
  std::string field;   // kStartOrGoalInvalid: "segment.start" / "segments[2].goal"
  std::string planner;  // "direct", "bump", "roadmap", "rrtconnect"
  std::vector<Joints> raw_path;
  std::vector<Joints> waypoints;  // smoothed, validated; start and goal exactly
  Trajectory trajectory;
  double straight_duration_s = 0;
  double plan_ms = 0, smooth_ms = 0, validate_ms = 0;
  std::string tried;  // e.g. "direct:blocked(forearm/post),roadmap:disconnected,rrtconnect:found"
  double path_length_rad = 0;  // sum over segments of the joint-space L2 length
  // Linear segments (linear_move.h): the TCP pose at each trajectory point, and the largest TCP
  // distance from the line the trace found.
  std::vector<Eigen::Isometry3d> tcp_path;
  double max_line_deviation = 0;
};


// A query whose world goes beyond the roadmap's static cell (QueryWorld): `space` then checks the
// whole world, the roadmap is searched in `roadmap_space` with `overlay` re-validating its edges.
struct QuerySpaces {
  const PlanningSpace* roadmap_space = nullptr;
  RoadmapOverlay overlay;
};

// `roadmap` may be null (not built yet): the roadmap step is then skipped.
// Throws StatusError INVALID_ARGUMENT (not finite or outside the limits, field named) for bad
// input, INTERNAL if a planned path fails the dense re-check, and CANCELLED once request.cancel is
// raised. Everything else is an outcome.
SegmentResult PlanOneSegment(const PlanningSpace& space, const Roadmap* roadmap,
                             const SegmentRequest& request, const QuerySpaces* world = nullptr);

}  // namespace cellplan::path
