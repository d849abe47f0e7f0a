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
    : space_(space), roadmap_(roadmap), configs_(std::move(configs)), options_(options) {
  links_.resize(configs_.size());
  dist_.resize(configs_.size());
  ramp_s_ = (space.v_max.array() / space.a_max.array()).maxCoeff();
}

const std::vector<std::pair<uint32_t, double>>& MoveEstimator::LinksOf(size_t i) {
  if (!links_[i]) links_[i] = roadmap_.Links(space_, configs_[i], options_.links, options_.check);
  return *links_[i];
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
  const auto& lb = LinksOf(to);
  if (lb.empty() || LinksOf(from).empty()) return out;
  if (dist_[from].empty()) dist_[from] = roadmap_.CruiseTimesFrom(space_, LinksOf(from));
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [node, t] : lb) best = std::min(best, dist_[from][node] + t);
  if (!std::isfinite(best)) return out;
  out.source = EstimateSource::kRoadmap;
  // Never below the straight move, which no path beats.
  out.time_s = std::max(straight, options_.roadmap_scale * CruiseToMoveTime(best, ramp_s_));
  return out;
}

}  // namespace cellplan::path
