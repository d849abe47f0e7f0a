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
                             std::vector<Joints> configs, const MoveEstimatorOptions& options,
                             EstimateCache* shared, std::string scope)
    : space_(space),
      roadmap_(roadmap),
      configs_(std::move(configs)),
      options_(options),
      cache_(shared),
      scope_(std::move(scope)),
      keys_(configs_.size()),
      links_(configs_.size()) {
  if (!cache_) {
    own_ = std::make_unique<EstimateCache>(EstimateCacheLimits{
        .max_entries = std::max<size_t>(1, configs_.size()), .max_bytes = options.max_cache_bytes});
    cache_ = own_.get();
  }
  ramp_s_ = (space.v_max.array() / space.a_max.array()).maxCoeff();
}

const std::string& MoveEstimator::KeyOf(size_t i) {
  if (keys_[i].empty()) keys_[i] = EstimateCache::Key(scope_, configs_[i]);
  return keys_[i];
}

std::shared_ptr<const MoveEstimator::Links> MoveEstimator::LinksOf(size_t i) {
  if (links_[i]) return links_[i];
  std::shared_ptr<const Links> links = cache_->GetLinks(KeyOf(i));
  if (!links) {
    links = cache_->InsertLinks(KeyOf(i),
                                roadmap_.Links(space_, configs_[i], options_.links, options_.check));
  }
  links_[i] = links;
  return links;
}

std::shared_ptr<const EstimateCache::CruiseTimes> MoveEstimator::DistancesFrom(size_t i,
                                                                               const Links& links) {
  if (auto hit = cache_->GetTimes(KeyOf(i))) return hit;
  return cache_->InsertTimes(KeyOf(i), roadmap_.CruiseTimesFrom(space_, links));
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
  out.time_s = options_.bump_scale > 0
                   ? std::max(straight, options_.bump_scale * straight)
                   : std::max(straight, options_.roadmap_scale * CruiseToMoveTime(best, ramp_s_));
  return out;
}

}  // namespace cellplan::path
