#include "services/path/lib/smoothing.h"

#include <algorithm>
#include <random>

#include "common/concurrency/thread_cpu_clock.h"
#include "services/path/lib/time_parameterization.h"

namespace cellplan::path {
namespace {

// The safety net counts this thread's CPU time: on a loaded machine the wall clock would cut the
// passes short and the same request would get another path.
using Clock = concurrency::ThreadCpuClock;

void DropDuplicates(std::vector<Joints>* path) {
  std::vector<Joints> out;
  for (const Joints& q : *path) {
    if (out.empty() || (q - out.back()).cwiseAbs().maxCoeff() > 1e-12) out.push_back(q);
  }
  if (out.size() == 1 && path->size() > 1) out.push_back(path->back());
  *path = std::move(out);
}

// From each kept vertex, jump to the farthest later vertex reachable in a straight line.
void ReduceVertices(const PlanningSpace& space, std::vector<Joints>* path,
                    const SmoothingOptions& options, Clock::time_point deadline,
                    SmoothingStats* stats) {
  const std::vector<Joints>& p = *path;
  if (p.size() <= 2) return;
  std::vector<Joints> out{p.front()};
  size_t i = 0;
  while (i + 1 < p.size()) {
    size_t next = i + 1;
    for (size_t j = p.size() - 1; j > i + 1; --j) {
      if (Clock::now() >= deadline) {
        stats->budget_hit = true;
        break;
      }
      if (CheckMotion(space, p[i], p[j], options.dense).valid) {
        next = j;
        break;
      }
    }
    stats->vertices_removed += static_cast<int>(next - i - 1);
    out.push_back(p[next]);
    i = next;
  }
  *path = std::move(out);
}

// Time-aware pass. Moves that cost no collision check are tried first: the objective is
// evaluated before the dense check, so only improving candidates are checked.
void MinimiseDuration(const PlanningSpace& space, std::vector<Joints>* path_io,
                      const SmoothingOptions& options, Clock::time_point deadline,
                      std::mt19937_64* rng, SmoothingStats* stats) {
  std::vector<Joints>& path = *path_io;
  if (path.size() <= 2) return;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // The executed duration: blends whose curve collides become stops, so a corner cut into an
  // obstacle is paid for here. BlendedDuration (no stops) screens candidates cheaply first.
  // Blends of candidates are checked at half the dense step: an optimiser pulling corners towards
  // obstacles would otherwise find blend curves that only the discretisation of the check lets
  // through.
  DenseCheckOptions fine = options.dense;
  fine.max_joint_step /= 2;
  fine.max_tcp_step /= 2;
  TimingOptions timing = options.timing;
  timing.sample_period = 1e9;  // duration only
  timing.dense = fine;
  double best = TimeParameterize(space, path, timing).duration;
  auto accept_if_better = [&](std::vector<Joints> cand, size_t first_seg, size_t last_seg) {
    // Only gains worth a dense check (0.5 %): small ones cost as much to verify as big ones.
    if (BlendedDuration(space, cand, timing) >= best * (1 - 0.005)) return false;
    for (size_t k = first_seg; k <= last_seg && k + 1 < cand.size(); ++k) {
      if (!CheckMotion(space, cand[k], cand[k + 1], options.dense).valid) return false;
    }
    const double d = TimeParameterize(space, cand, timing).duration;
    if (d >= best - 1e-4) return false;
    path = std::move(cand);
    best = d;
    ++stats->shortcuts_kept;
    return true;
  };
  for (int it = 0; it < options.max_time_moves; ++it) {
    if (Clock::now() >= deadline) {
      stats->budget_hit = true;
      return;
    }
    const size_t n = path.size();
    if (n <= 2) return;
    ++stats->shortcuts_tried;
    const double r = unit(*rng);
    const size_t i = 1 + static_cast<size_t>(unit(*rng) * (n - 2));  // an interior vertex
    std::vector<Joints> cand = path;
    if (r < 0.2) {
      // Drop it.
      cand.erase(cand.begin() + i);
      if (accept_if_better(std::move(cand), i - 1, i - 1)) ++stats->vertices_removed;
    } else if (r < 0.35 && n < 10) {
      // Cut its corner: two points on its two segments instead (only the new middle segment needs
      // a check). Blends through two gentle corners are much faster than through one sharp one
      // when the moves are acceleration-bound.
      const double f = 0.2 + 0.3 * unit(*rng);
      const Joints p = path[i] + f * (path[i - 1] - path[i]);
      const Joints q = path[i] + f * (path[i + 1] - path[i]);
      cand[i] = p;
      cand.insert(cand.begin() + i + 1, q);
      accept_if_better(std::move(cand), i, i);
    } else {
      // Pull it part of the way to the midpoint of its neighbours or to the start-goal line.
      const double f = 0.1 + 0.5 * unit(*rng);
      Joints target;
      if (r < 0.7) {
        target = 0.5 * (path[i - 1] + path[i + 1]);
      } else {
        const Joints ab = path.back() - path.front();
        const double t = std::clamp(ab.dot(path[i] - path.front()) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
        target = path.front() + t * ab;
      }
      cand[i] = path[i] + f * (target - path[i]);
      accept_if_better(std::move(cand), i - 1, i);
    }
  }
}

}  // namespace

double PathCost(const PlanningSpace& space, const std::vector<Joints>& path) {
  double c = 0;
  for (size_t i = 0; i + 1 < path.size(); ++i) c += MotionCost(space, path[i], path[i + 1]);
  return c;
}

std::vector<Joints> SmoothPath(const PlanningSpace& space, std::vector<Joints> path,
                               const SmoothingOptions& options, SmoothingStats* stats) {
  SmoothingStats local;
  if (!stats) stats = &local;
  const Clock::time_point deadline =
      Clock::now() + std::chrono::microseconds(static_cast<int64_t>(options.budget_ms * 1000));
  DropDuplicates(&path);
  ReduceVertices(space, &path, options, deadline, stats);

  std::mt19937_64 rng(options.seed ^ 0x5DEECE66Dull);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Length shortcuts add two vertices each; the time-aware pass does better on its own.
  const int length_shortcuts = options.minimise_duration ? 0 : options.max_shortcuts;
  for (int it = 0; it < length_shortcuts && path.size() > 2; ++it) {
    if (Clock::now() >= deadline) {
      stats->budget_hit = true;
      break;
    }
    // Cumulative cost along the path, to pick points uniformly by cost.
    std::vector<double> cum{0.0};
    for (size_t i = 0; i + 1 < path.size(); ++i) {
      cum.push_back(cum.back() + MotionCost(space, path[i], path[i + 1]));
    }
    double s1 = unit(rng) * cum.back(), s2 = unit(rng) * cum.back();
    if (s1 > s2) std::swap(s1, s2);
    auto locate = [&](double s, size_t* seg) {
      size_t k = std::upper_bound(cum.begin(), cum.end(), s) - cum.begin();
      k = std::clamp<size_t>(k, 1, path.size() - 1) - 1;
      *seg = k;
      const double len = cum[k + 1] - cum[k];
      const double t = len > 0 ? (s - cum[k]) / len : 0.0;
      return Joints(path[k] + t * (path[k + 1] - path[k]));
    };
    size_t seg1 = 0, seg2 = 0;
    const Joints a = locate(s1, &seg1), b = locate(s2, &seg2);
    if (seg1 == seg2) continue;  // both on one straight segment: nothing to gain
    ++stats->shortcuts_tried;
    const double old_cost = MotionCost(space, a, path[seg1 + 1]) + (cum[seg2] - cum[seg1 + 1]) +
                            MotionCost(space, path[seg2], b);
    if (MotionCost(space, a, b) >= old_cost - 1e-9) continue;
    if (!CheckMotion(space, a, b, options.dense).valid) continue;
    std::vector<Joints> next(path.begin(), path.begin() + seg1 + 1);
    next.push_back(a);
    next.push_back(b);
    next.insert(next.end(), path.begin() + seg2 + 1, path.end());
    DropDuplicates(&next);
    path = std::move(next);
    ++stats->shortcuts_kept;
  }
  ReduceVertices(space, &path, options, deadline, stats);
  if (options.minimise_duration) MinimiseDuration(space, &path, options, deadline, &rng, stats);
  return path;
}

}  // namespace cellplan::path
