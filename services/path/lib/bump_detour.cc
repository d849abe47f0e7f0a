#include "services/path/lib/bump_detour.h"

#include <algorithm>
#include <random>

namespace cellplan::path {
namespace {

struct Candidate {
  std::vector<Joints> path;
  double duration = 0;
};

std::vector<Joints> Bumped(const Joints& a, const Joints& b, int shape, const Joints& d) {
  const Joints ab = b - a;
  if (shape == 0) return {a, Joints(a + 0.5 * ab + d), b};
  return {a, Joints(a + 0.3 * ab + d), Joints(a + 0.7 * ab + d), b};
}

bool ViasWithinLimits(const PlanningSpace& space, const std::vector<Joints>& path) {
  for (size_t v = 1; v + 1 < path.size(); ++v) {
    if (!space.WithinLimits(path[v])) return false;
  }
  return true;
}

// A few states across every segment and the via points: most blocked candidates fail here,
// before a full coarse check of a free first segment is paid for a blocked second one.
bool SpotChecksFree(const PlanningSpace& space, const std::vector<Joints>& path) {
  for (size_t v = 1; v + 1 < path.size(); ++v) {
    if (!space.IsValid(path[v])) return false;
  }
  for (const double t : {0.5, 0.25, 0.75}) {
    for (size_t i = 0; i + 1 < path.size(); ++i) {
      if (!space.IsValid(path[i] + t * (path[i + 1] - path[i]))) return false;
    }
  }
  return true;
}

}  // namespace

BumpDetour FindBumpDetour(const PlanningSpace& space, const Joints& a, const Joints& b,
                          const BumpDetourOptions& options,
                          concurrency::ThreadCpuClock::time_point cpu_deadline) {
  BumpDetour out;
  TimingOptions timing = options.timing;
  timing.sample_period = 1e9;  // durations only
  timing.check_blends = false;
  TimingOptions screen_timing = timing;  // blends checked as coarsely as the polyline
  screen_timing.check_blends = true;
  screen_timing.dense = options.screen;
  TimingOptions dense_timing = timing;  // as the segment is timed
  dense_timing.check_blends = true;
  dense_timing.dense = options.dense;
  out.straight = BlendedDuration(space, {a, b}, timing);
  std::mt19937_64 rng(options.seed ^ 0xB0B5DE70ull);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // The coarse-valid improvements in the order found: each faster than the one before.
  std::vector<Candidate> found;
  Joints best_d = Joints::Zero();
  int best_shape = 0;
  while (out.candidates < options.max_candidates &&
         concurrency::ThreadCpuClock::now() < cpu_deadline) {
    const double best = found.empty() ? std::numeric_limits<double>::infinity()
                                      : found.back().duration;
    if (best <= options.good_enough * out.straight) break;
    if (found.empty() && out.candidates >= options.max_candidates_without_detour) break;
    ++out.candidates;
    const bool local = !found.empty() && unit(rng) < options.local_share;
    Joints d;
    for (int k = 0; k < kDof; ++k) {
      const double u = 2 * unit(rng) - 1;
      d[k] = local ? best_d[k] + options.local_scale * options.range[k] * u : options.range[k] * u;
    }
    const int shape = local ? best_shape : (unit(rng) < 0.5 ? 0 : 1);
    std::vector<Joints> path = Bumped(a, b, shape, d);
    if (!ViasWithinLimits(space, path)) continue;
    if (BlendedDuration(space, path, timing) >= best) continue;
    ++out.screened;
    if (!SpotChecksFree(space, path) || !CheckPath(space, path, options.screen).valid) continue;
    // The executed curve cuts the corners: a blend into the obstacle is shrunk (slower).
    const double duration = TimeParameterize(space, path, screen_timing).duration;
    if (duration >= best) continue;
    found.push_back({std::move(path), duration});
    best_d = d;
    best_shape = shape;
  }
  // Fastest first, through the checks every planned path passes (the polyline, then its blends);
  // the best of those that pass, stopping at the first good enough.
  for (auto it = found.rbegin(); it != found.rend() && out.dense_checked < options.max_dense_checks;
       ++it) {
    ++out.dense_checked;
    if (!CheckPath(space, it->path, options.dense).valid) continue;
    const double duration = TimeParameterize(space, it->path, dense_timing).duration;
    if (out.path.empty() || duration < out.duration) {
      out.path = it->path;
      out.duration = duration;
    }
    if (out.duration <= options.good_enough * out.straight) break;
  }
  return out;
}

}  // namespace cellplan::path
