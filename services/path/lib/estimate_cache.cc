#include "services/path/lib/estimate_cache.h"

#include <cstring>

namespace cellplan::path {

EstimateCache::EstimateCache(EstimateCacheLimits limits)
    : links_({.max_entries = limits.max_entries, .max_bytes = limits.max_bytes}),
      times_({.max_entries = limits.max_entries, .max_bytes = limits.max_bytes}) {}

std::string EstimateCache::Scope(const std::string& scene_hash, const std::string& context,
                                 uint64_t roadmap_fingerprint) {
  return scene_hash + '\n' + context + '\n' + std::to_string(roadmap_fingerprint) + '\n';
}

std::string EstimateCache::Key(const std::string& scope, const Joints& q) {
  std::string key = scope;
  const size_t at = key.size();
  key.resize(at + kDof * sizeof(double));
  std::memcpy(key.data() + at, q.data(), kDof * sizeof(double));
  return key;
}

std::shared_ptr<const EstimateCache::Links> EstimateCache::InsertLinks(const std::string& key,
                                                                       Links links) {
  const size_t bytes = key.size() + sizeof(Links) + links.size() * sizeof(Links::value_type);
  return links_.Insert(key, std::make_shared<const Links>(std::move(links)), bytes);
}

std::shared_ptr<const EstimateCache::CruiseTimes> EstimateCache::InsertTimes(const std::string& key,
                                                                             CruiseTimes times) {
  const size_t bytes = key.size() + sizeof(CruiseTimes) + times.size() * sizeof(double);
  return times_.Insert(key, std::make_shared<const CruiseTimes>(std::move(times)), bytes);
}

}  // namespace cellplan::path
