#pragma once
// Cheap execution-time estimates of many moves between a fixed set of configurations, for the
// sequencer's cost matrix: the straight joint move when it is free, else the roadmap's shortest
// path. Each configuration is linked to the roadmap once (a few coarse straight checks); each
// source configuration costs one Dijkstra over the roadmap (~1500 nodes), cached; a pair then
// costs one coarse straight check and a minimum over the target's links. Links and distances live
// in an EstimateCache (two common bounded LRUs): the path service's, shared by every call on the
// same scene and context, so a configuration sent again in a later batch is not linked again; or,
// without one, the estimator's own (max_cache_bytes each; a request's distances were up to 10000
// sources x 1500 nodes x 8 B = 120 MB unbounded; a source evicted past the bound is searched
// again).
//
// The roadmap path's time is its cruise time D (sum over its edges of the slowest joint's travel
// over v_max) timed as one straight move of that length: D + v/a when D >= v/a, else 2 sqrt(D v/a)
// (v/a: the largest over joints), times roadmap_scale. The graph path is longer than the smoothed
// path the planner returns; roadmap_scale = 0.8 is measured (path_bench: the unscaled estimate
// summed to 1.25x the planned durations of 100 task-like detours). With bump detours on (the
// path service's default) a blocked move lasts about as long as the straight one, and its estimate
// is bump_scale x the straight move instead.
//
// Thread model: one per request, used by one thread (its per-request memo is not shared); the
// EstimateCache it is given may be shared by any number of them (see estimate_cache.h).
#include <cstdint>
#include <memory>
#include <vector>

#include <string>

#include "services/path/lib/estimate_cache.h"
#include "services/path/lib/planning_space.h"
#include "services/path/lib/roadmap.h"

namespace cellplan::path {

enum class EstimateSource { kStraight, kRoadmap, kNoPath };

struct MoveEstimate {
  EstimateSource source = EstimateSource::kNoPath;
  double time_s = 0;  // kNoPath: 0
};

struct MoveEstimatorOptions {
  int links = 5;                              // roadmap nodes each configuration is linked to
  DenseCheckOptions check = kLocateCheck;     // straight moves and links: coarse, as Locate
  double roadmap_scale = 0.8;                 // planned / graph-path time, measured (see above)
  // > 0: the planner answers blocked moves with bump detours (bump_detour.h), which last about as
  // long as the straight move; a blocked move the roadmap joins is then estimated as bump_scale x
  // the straight move (measured, kBumpEstimateScale), the roadmap telling only whether one exists.
  double bump_scale = 0;
  size_t max_cache_bytes = size_t{32} << 20;  // own caches (no shared one): per cache
};

// Executed / straight of the demo cell's blocked transfers planned with bump detours, measured
// (tests/bench/path/detour_bench.cc, REPORT.md "Bump detours").
inline constexpr double kBumpEstimateScale = 1.02;

class MoveEstimator {
 public:
  // `roadmap` must be Complete() and outlive the estimator. `shared` (optional; must outlive the
  // estimator): the cache of every call on this roadmap, under `scope` (EstimateCache::Scope of
  // the scene, context and roadmap; every config must be collision-free in `space`, which must be
  // the scope's). Null: the estimator's own cache, options.max_cache_bytes per LRU.
  MoveEstimator(const PlanningSpace& space, const Roadmap& roadmap, std::vector<Joints> configs,
                const MoveEstimatorOptions& options = {}, EstimateCache* shared = nullptr,
                std::string scope = "");
  MoveEstimate Estimate(size_t from, size_t to);

 private:
  using Links = EstimateCache::Links;
  const std::string& KeyOf(size_t i);
  std::shared_ptr<const Links> LinksOf(size_t i);
  std::shared_ptr<const EstimateCache::CruiseTimes> DistancesFrom(size_t i, const Links& links);
  const PlanningSpace& space_;
  const Roadmap& roadmap_;
  std::vector<Joints> configs_;
  MoveEstimatorOptions options_;
  std::unique_ptr<EstimateCache> own_;  // when no shared cache is given
  EstimateCache* cache_;
  std::string scope_;
  std::vector<std::string> keys_;  // per config, computed at first use ("" = not yet)
  std::vector<std::shared_ptr<const Links>> links_;  // per config: this request's memo (small)
  double ramp_s_ = 0;              // max over joints of v_max / a_max
};

// The time of one straight move of cruise time d (s) with ramp v/a (s).
double CruiseToMoveTime(double cruise_s, double ramp_s);

}  // namespace cellplan::path
