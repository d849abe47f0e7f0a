// MoveEstimator on a synthetic joint space with a wall: straight times where the move is free,
// roadmap times around the wall, the same estimates when its bounded caches evict, and a cache
// shared between estimators (the path service's, between EstimateMoves calls) that links each
// configuration once per scope.
#include "services/path/lib/move_estimator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "common/motion/motion_time.h"
#include "common/status/status.h"
#include "services/path/lib/roadmap.h"

namespace cellplan::path {
namespace {

// A wall across q0 in [-0.3, 0.3] with a gap only where q1 > 1.5.
PlanningSpace WallSpace() {
  PlanningSpace s;
  s.lower = Joints::Constant(-M_PI);
  s.upper = Joints::Constant(M_PI);
  s.v_max = Joints::Constant(M_PI);
  s.a_max = Joints::Constant(2 * M_PI);
  s.check = [](const Joints& q) {
    if (std::abs(q[0]) < 0.3 && q[1] < 1.5) return StateCheck{false, "upper_arm", "wall"};
    return StateCheck{};
  };
  return s;
}

Joints J(double a, double b, double c = 0) {
  Joints q;
  q << a, b, c, 0, 0, 0;
  return q;
}

class WallEstimates : public ::testing::Test {
 protected:
  void SetUp() override {
    space_ = WallSpace();
    RoadmapOptions o;
    o.num_nodes = 300;
    o.seed = 7;
    o.seeds = {J(0, 2.0), J(-0.6, 1.8), J(0.6, 1.8)};
    roadmap_ = Roadmap::Sample(space_, o);
    ASSERT_TRUE(roadmap_);
    ASSERT_TRUE(roadmap_->ValidateAllEdges(space_));
    ASSERT_TRUE(roadmap_->Complete());
  }
  // Left of the wall: 0, 1, 2; right: 3, 4, 5.
  std::vector<Joints> Configs() const {
    return {J(-1.2, 0), J(-1.4, 0.4, 0.3), J(-1.0, -0.3), J(1.2, 0), J(1.4, 0.4, 0.3), J(1.0, -0.3)};
  }
  // Every ordered pair, sources interleaved so that a one-entry cache misses on most calls.
  static std::vector<std::pair<size_t, size_t>> Pairs() {
    std::vector<std::pair<size_t, size_t>> out;
    for (size_t to = 0; to < 6; ++to)
      for (size_t from = 0; from < 6; ++from)
        if (from != to) out.emplace_back(from, to);
    return out;
  }
  PlanningSpace space_;
  std::unique_ptr<Roadmap> roadmap_;
};

TEST_F(WallEstimates, StraightOnOneSideRoadmapAcrossTheWall) {
  MoveEstimator est(space_, *roadmap_, Configs());
  const MoveEstimate same_side = est.Estimate(0, 1);
  EXPECT_EQ(same_side.source, EstimateSource::kStraight);
  EXPECT_GT(same_side.time_s, 0);
  const MoveEstimate across = est.Estimate(0, 3);
  EXPECT_EQ(across.source, EstimateSource::kRoadmap);
  // Never below the straight move through the wall, which no path beats.
  const std::vector<Joints> c = Configs();
  const Joints& a = c[0];
  const Joints& b = c[3];
  const double straight = motion::MoveTime(std::span<const double>(a.data(), kDof),
                                           std::span<const double>(b.data(), kDof),
                                           std::span<const double>(space_.v_max.data(), kDof),
                                           std::span<const double>(space_.a_max.data(), kDof));
  EXPECT_GE(across.time_s, straight - 1e-12);
}

TEST_F(WallEstimates, WithBumpDetoursABlockedMoveIsTheScaledStraightMove) {
  MoveEstimatorOptions o;
  o.bump_scale = 1.02;
  MoveEstimator bump(space_, *roadmap_, Configs(), o);
  MoveEstimator graph(space_, *roadmap_, Configs());
  const std::vector<Joints> c = Configs();
  for (const auto& [from, to] : Pairs()) {
    const MoveEstimate e = bump.Estimate(from, to);
    const MoveEstimate g = graph.Estimate(from, to);
    EXPECT_EQ(e.source, g.source) << from << " -> " << to;  // the roadmap still says which
    const double straight = motion::MoveTime(c[from], c[to], space_.v_max, space_.a_max);
    if (e.source == EstimateSource::kStraight) {
      EXPECT_DOUBLE_EQ(e.time_s, straight);
    } else {
      ASSERT_EQ(e.source, EstimateSource::kRoadmap);
      EXPECT_NEAR(e.time_s, 1.02 * straight, 1e-12) << from << " -> " << to;
    }
  }
}

TEST_F(WallEstimates, EvictingCachesGiveTheSameEstimates) {
  MoveEstimator unbounded(space_, *roadmap_, Configs());
  MoveEstimatorOptions tiny;
  tiny.max_cache_bytes = 1;  // each cache keeps only the entry just inserted
  MoveEstimator bounded(space_, *roadmap_, Configs(), tiny);
  int roadmap_estimates = 0;
  for (int round = 0; round < 2; ++round) {
    for (const auto& [from, to] : Pairs()) {
      const MoveEstimate a = unbounded.Estimate(from, to);
      const MoveEstimate b = bounded.Estimate(from, to);
      EXPECT_EQ(a.source, b.source) << from << " -> " << to;
      EXPECT_DOUBLE_EQ(a.time_s, b.time_s) << from << " -> " << to;
      roadmap_estimates += a.source == EstimateSource::kRoadmap;
    }
  }
  EXPECT_EQ(roadmap_estimates, 2 * 2 * 3 * 3);  // every pair across the wall, both ways, twice
}

TEST_F(WallEstimates, ASharedCacheLinksEachConfigurationOncePerScope) {
  EstimateCache shared;
  const std::string scope = EstimateCache::Scope("cellhash", "empty", 1);
  std::vector<MoveEstimate> first, again;
  {
    MoveEstimator est(space_, *roadmap_, Configs(), {}, &shared, scope);
    for (const auto& [from, to] : Pairs()) first.push_back(est.Estimate(from, to));
  }
  const cache::LruStats after_first = shared.links_stats();
  EXPECT_EQ(after_first.entries, 6u);  // every configuration has a move across the wall
  EXPECT_EQ(shared.times_stats().entries, 6u);
  // A later call over the same configurations, in another order: nothing linked or searched
  // again, the same estimates.
  std::vector<Joints> reversed = Configs();
  std::reverse(reversed.begin(), reversed.end());
  {
    MoveEstimator est(space_, *roadmap_, reversed, {}, &shared, scope);
    for (const auto& [from, to] : Pairs()) again.push_back(est.Estimate(5 - from, 5 - to));
  }
  EXPECT_EQ(shared.links_stats().misses, after_first.misses);
  EXPECT_EQ(shared.links_stats().entries, 6u);
  EXPECT_EQ(shared.times_stats().entries, 6u);
  ASSERT_EQ(first.size(), again.size());
  for (size_t k = 0; k < first.size(); ++k) {
    EXPECT_EQ(first[k].source, again[k].source) << k;
    EXPECT_DOUBLE_EQ(first[k].time_s, again[k].time_s) << k;
  }
  for (const Joints& q : Configs()) EXPECT_TRUE(shared.Linked(EstimateCache::Key(scope, q)));
  // Another scope (another scene, context or roadmap) shares nothing.
  const std::string other = EstimateCache::Scope("cellhash", "holding:box", 1);
  EXPECT_FALSE(shared.Linked(EstimateCache::Key(other, Configs()[0])));
  EXPECT_NE(EstimateCache::Scope("cellhash", "empty", 2), scope);
  MoveEstimator est(space_, *roadmap_, Configs(), {}, &shared, other);
  EXPECT_EQ(est.Estimate(0, 3).source, EstimateSource::kRoadmap);
  EXPECT_EQ(shared.links_stats().entries, 8u);  // 0 and 3 in the other scope
}

TEST(EstimateCacheTest, BoundedByBytes) {
  EstimateCache cache({.max_entries = 100, .max_bytes = 1});
  const std::string scope = EstimateCache::Scope("h", "empty", 1);
  const std::string a = EstimateCache::Key(scope, J(0, 0)), b = EstimateCache::Key(scope, J(0, 1));
  EXPECT_NE(a, b);
  cache.InsertTimes(a, std::vector<double>(1500, 1.0));
  cache.InsertTimes(b, std::vector<double>(1500, 2.0));
  EXPECT_EQ(cache.times_stats().entries, 1u);  // only the entry just inserted
  EXPECT_FALSE(cache.GetTimes(a));
  ASSERT_TRUE(cache.GetTimes(b));
  EXPECT_EQ((*cache.GetTimes(b))[0], 2.0);
}

}  // namespace
}  // namespace cellplan::path
