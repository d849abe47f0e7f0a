#pragma once
// What MoveEstimator keeps between EstimateMoves calls: each configuration's links to the roadmap
// (a few coarse straight checks, milliseconds) and the roadmap's cruise times from it (one
// Dijkstra). The improvement rounds send many batches over the same grasps and put-downs; with
// this cache a configuration is checked and linked once per scene and context, not once per call.
//
// Keys: a scope naming everything the values depend on besides the configuration (scene hash,
// context, the roadmap's fingerprint; see Scope) and the configuration's exact bits. A
// configuration is inserted only after it was checked collision-free in that scope's advice space,
// so a hit also stands for that check (Linked).
//
// Bounded: two common LRUs (links; cruise times, 8 B per roadmap node) of max_bytes each; an
// evicted entry is computed again.
//
// Thread model: shared by every request thread of a PathService; every method may be called from
// any thread at once (the LRUs guard themselves); values are immutable and shared. Two requests
// missing the same key at once both compute it and the first insert wins (the values are equal).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/cache/lru_cache.h"
#include "services/path/lib/planning_space.h"

namespace cellplan::path {

struct EstimateCacheLimits {
  size_t max_entries = 20000;                 // per LRU
  size_t max_bytes = size_t{32} << 20;        // per LRU; cruise times: 1500 nodes -> ~2700 sources
};

class EstimateCache {
 public:
  using Links = std::vector<std::pair<uint32_t, double>>;  // roadmap node, cruise time
  using CruiseTimes = std::vector<double>;                  // per roadmap node

  explicit EstimateCache(EstimateCacheLimits limits = {});

  // The scope of one roadmap: scene hash, context ("empty", "holding:<type>") and the fingerprint
  // of the roadmap's options (a changed roadmap gets other keys).
  static std::string Scope(const std::string& scene_hash, const std::string& context,
                           uint64_t roadmap_fingerprint);
  // The key of `q` in `scope`.
  static std::string Key(const std::string& scope, const Joints& q);

  std::shared_ptr<const Links> GetLinks(const std::string& key) { return links_.Get(key); }
  std::shared_ptr<const Links> InsertLinks(const std::string& key, Links links);
  // Whether `key` has links, i.e. was checked free and linked in its scope (counts as a hit).
  bool Linked(const std::string& key) { return links_.Get(key) != nullptr; }

  std::shared_ptr<const CruiseTimes> GetTimes(const std::string& key) { return times_.Get(key); }
  std::shared_ptr<const CruiseTimes> InsertTimes(const std::string& key, CruiseTimes times);

  cache::LruStats links_stats() const { return links_.stats(); }
  cache::LruStats times_stats() const { return times_.stats(); }

 private:
  cache::LruCache<std::string, const Links> links_;
  cache::LruCache<std::string, const CruiseTimes> times_;
};

}  // namespace cellplan::path
