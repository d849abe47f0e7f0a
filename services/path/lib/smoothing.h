#pragma once
// Path shortening within a time budget: greedy vertex reduction, then (length mode only) random partial shortcuts
// (straight joint-space segments between two points anywhere on the path), then vertex reduction
// again; then (minimise_duration) a pass on the timed duration: shortcuts and pulls of interior
// vertices towards their neighbours' chord, kept when the blended duration drops. A step is kept only if its new segment passes the dense check, so a step that would break
// validity is undone before it lands; the caller still re-validates the whole result.
#include <chrono>
#include <cstdint>
#include <vector>

#include "services/path/lib/dense_validator.h"
#include "services/path/lib/planning_space.h"
#include "services/path/lib/time_parameterization.h"

namespace cellplan::path {

struct SmoothingOptions {
  // A safety net in CPU time of the calling thread (not wall time, which load stretches): the
  // move counts below are what bound the work.
  double budget_ms = 20;
  int max_shortcuts = 60;  // bound on attempts, so that the result is reproducible on fast machines
  int max_time_moves = 30;  // the same for the time-aware pass (each improving move is checked)
  uint64_t seed = 1;
  DenseCheckOptions dense;
  // After the length-based passes, shortcuts and vertex moves are kept only when they shorten the
  // blended duration (BlendedDuration), which is what the arm executes.
  bool minimise_duration = true;
  // The timing whose duration is minimised (the one the segment is executed with); its
  // sample_period and dense check are the smoother's own.
  TimingOptions timing;
};

struct SmoothingStats {
  int shortcuts_tried = 0;
  int shortcuts_kept = 0;
  int vertices_removed = 0;
  bool budget_hit = false;
};

// Path cost used for shortening: sum of MotionCost over segments.
double PathCost(const PlanningSpace& space, const std::vector<Joints>& path);

std::vector<Joints> SmoothPath(const PlanningSpace& space, std::vector<Joints> path,
                               const SmoothingOptions& options, SmoothingStats* stats = nullptr);

}  // namespace cellplan::path
