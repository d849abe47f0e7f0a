#include "services/path/lib/smoothing.h"

#include <algorithm>
#include <random>

namespace cellplan::path {
namespace {

using Clock = std::chrono::steady_clock;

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
  for (int it = 0; it < options.max_shortcuts && path.size() > 2; ++it) {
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
  return path;
}

}  // namespace cellplan::path
