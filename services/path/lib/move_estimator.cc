#include "services/path/lib/move_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "common/motion/motion_time.h"
#include "services/path/lib/dense_validator.h"

namespace cellplan::path {

double CruiseToMoveTime(double d, double ramp) {
  if (d <= 0) return 0;
  return d >= ramp ? d + ramp : 2 * std::sqrt(d * ramp);
}

MoveEstimator::MoveEstimator(const PlanningSpace& space, const Roadmap& roadmap,
                             std::vector<Joints> configs, const MoveEstimatorOptions& options)
    : space_(space),
      roadmap_(roadmap),
      configs_(std::move(configs)),
      options_(options),
      links_({.max_entries = configs_.size(), .max_bytes = options.max_cache_bytes}),
      dist_({.max_entries = configs_.size(), .max_bytes = options.max_cache_bytes}) {
  ramp_s_ = (space.v_max.array() / space.a_max.array()).maxCoeff();
}

std::shared_ptr<const MoveEstimator::Links> MoveEstimator::LinksOf(size_t i) {
  if (auto hit = links_.Get(i)) return hit;
  auto links = std::make_shared<const Links>(
      roadmap_.Links(space_, configs_[i], options_.links, options_.check));
  const size_t bytes = sizeof(Links) + links->size() * sizeof(Links::value_type);
  return links_.Insert(i, std::move(links), bytes);
}

std::shared_ptr<const std::vector<double>> MoveEstimator::DistancesFrom(size_t i, const Links& links) {
  if (auto hit = dist_.Get(i)) return hit;
  auto dist = std::make_shared<const std::vector<double>>(roadmap_.CruiseTimesFrom(space_, links));
  const size_t bytes = sizeof(std::vector<double>) + dist->size() * sizeof(double);
  return dist_.Insert(i, std::move(dist), bytes);
}

MoveEstimate MoveEstimator::Estimate(size_t from, size_t to) {
  const Joints& a = configs_[from];
  const Joints& b = configs_[to];
  MoveEstimate out;
  const double straight = motion::MoveTime(std::span<const double>(a.data(), kDof),
                                           std::span<const double>(b.data(), kDof),
                                           std::span<const double>(space_.v_max.data(), kDof),
                                           std::span<const double>(space_.a_max.data(), kDof));
  if (CheckMotion(space_, a, b, options_.check).valid) {
    out.source = EstimateSource::kStraight;
    out.time_s = straight;
    return out;
  }
  const auto lb = LinksOf(to);
  if (lb->empty()) return out;
  const auto la = LinksOf(from);
  if (la->empty()) return out;
  const auto dist = DistancesFrom(from, *la);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [node, t] : *lb) best = std::min(best, (*dist)[node] + t);
  if (!std::isfinite(best)) return out;
  out.source = EstimateSource::kRoadmap;
  // Never below the straight move, which no path beats.
  out.time_s = std::max(straight, options_.roadmap_scale * CruiseToMoveTime(best, ramp_s_));
  return out;
}

}  // namespace cellplan::path
