#pragma once
// A bounded least-recently-used cache, by entry count and by bytes: the one cache every service
// uses for what it keeps between requests (IK's collision models, the path service's cells).
//
// Thread model: every method may be called from any thread at once; one mutex guards the whole
// cache and is never held while user code runs. Values are shared: an entry evicted while a
// request still uses it lives until that request lets go. `on_evict` runs on the thread whose
// Insert caused the eviction, after the lock is released, once per evicted entry.
#include <cstddef>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <utility>
#include <vector>

namespace cellplan::cache {

struct LruLimits {
  size_t max_entries = 4;       // at least 1 entry is always kept
  size_t max_bytes = 1u << 30;  // the entry just inserted is kept even if it alone is larger
};

struct LruStats {
  size_t entries = 0, bytes = 0;
  size_t hits = 0, misses = 0, evictions = 0;
};

template <class Key, class Value, class Hash = std::hash<Key>>
class LruCache {
 public:
  using Ptr = std::shared_ptr<Value>;
  using OnEvict = std::function<void(const Key&, const Ptr&)>;

  explicit LruCache(LruLimits limits, OnEvict on_evict = {})
      : limits_(limits), on_evict_(std::move(on_evict)) {
    if (limits_.max_entries == 0) limits_.max_entries = 1;
  }
  LruCache(const LruCache&) = delete;
  LruCache& operator=(const LruCache&) = delete;

  // The entry, now the most recent; null (a miss) if absent.
  Ptr Get(const Key& key) {
    std::lock_guard lock(mu_);
    auto it = index_.find(key);
    if (it == index_.end()) {
      ++stats_.misses;
      return nullptr;
    }
    ++stats_.hits;
    lru_.splice(lru_.begin(), lru_, it->second);
    return it->second->value;
  }

  // Inserts `value` (accounted as `bytes`) as the most recent entry and evicts the least recent
  // ones until both limits hold. If `key` is already present (a concurrent miss won the race),
  // that entry is kept, made most recent and returned instead.
  Ptr Insert(const Key& key, Ptr value, size_t bytes) {
    std::vector<Entry> evicted;
    Ptr out;
    {
      std::lock_guard lock(mu_);
      auto it = index_.find(key);
      if (it != index_.end()) {
        lru_.splice(lru_.begin(), lru_, it->second);
        return it->second->value;
      }
      lru_.push_front(Entry{key, std::move(value), bytes});
      index_.emplace(key, lru_.begin());
      stats_.bytes += bytes;
      while (lru_.size() > 1 &&
             (lru_.size() > limits_.max_entries || stats_.bytes > limits_.max_bytes)) {
        Entry& victim = lru_.back();
        stats_.bytes -= victim.bytes;
        ++stats_.evictions;
        index_.erase(victim.key);
        evicted.push_back(std::move(victim));
        lru_.pop_back();
      }
      out = lru_.front().value;
    }
    if (on_evict_) {
      for (const Entry& e : evicted) on_evict_(e.key, e.value);
    }
    return out;  // `evicted` lets go of its values here, outside the lock
  }

  LruStats stats() const {
    std::lock_guard lock(mu_);
    LruStats s = stats_;
    s.entries = lru_.size();
    return s;
  }

 private:
  struct Entry {
    Key key;
    Ptr value;
    size_t bytes = 0;
  };
  LruLimits limits_;
  const OnEvict on_evict_;
  mutable std::mutex mu_;
  std::list<Entry> lru_;  // most recent first
  std::unordered_map<Key, typename std::list<Entry>::iterator, Hash> index_;
  LruStats stats_;
};

}  // namespace cellplan::cache
