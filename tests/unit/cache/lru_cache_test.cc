#include "common/cache/lru_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

namespace cellplan::cache {
namespace {

using Cache = LruCache<std::string, int>;

std::shared_ptr<int> V(int v) { return std::make_shared<int>(v); }

TEST(LruCache, EvictsTheLeastRecentlyUsedByCount) {
  std::vector<std::string> evicted;
  Cache c({.max_entries = 2, .max_bytes = 1000},
          [&](const std::string& k, const std::shared_ptr<int>&) { evicted.push_back(k); });
  c.Insert("a", V(1), 1);
  c.Insert("b", V(2), 1);
  ASSERT_TRUE(c.Get("a"));  // b is now the least recent
  c.Insert("c", V(3), 1);
  EXPECT_EQ(evicted, std::vector<std::string>{"b"});
  EXPECT_FALSE(c.Get("b"));
  EXPECT_EQ(*c.Get("a"), 1);
  EXPECT_EQ(*c.Get("c"), 3);
  const LruStats s = c.stats();
  EXPECT_EQ(s.entries, 2u);
  EXPECT_EQ(s.evictions, 1u);
  EXPECT_EQ(s.hits, 3u);
  EXPECT_EQ(s.misses, 1u);
}

TEST(LruCache, EvictsByBytesButKeepsTheNewestEvenIfAloneTooLarge) {
  std::vector<std::string> evicted;
  Cache c({.max_entries = 10, .max_bytes = 100},
          [&](const std::string& k, const std::shared_ptr<int>&) { evicted.push_back(k); });
  c.Insert("a", V(1), 40);
  c.Insert("b", V(2), 40);
  EXPECT_EQ(c.stats().bytes, 80u);
  c.Insert("c", V(3), 40);  // 120 > 100: a goes
  EXPECT_EQ(evicted, std::vector<std::string>{"a"});
  EXPECT_EQ(c.stats().bytes, 80u);
  c.Insert("huge", V(4), 500);
  EXPECT_EQ(evicted, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(c.stats().entries, 1u);
  EXPECT_EQ(*c.Get("huge"), 4);
}

TEST(LruCache, TheFirstInsertOfAKeyWins) {
  Cache c({.max_entries = 4, .max_bytes = 100});
  const auto first = c.Insert("a", V(1), 10);
  const auto second = c.Insert("a", V(2), 10);
  EXPECT_EQ(first.get(), second.get());
  EXPECT_EQ(*second, 1);
  EXPECT_EQ(c.stats().bytes, 10u);
  EXPECT_EQ(c.stats().entries, 1u);
}

TEST(LruCache, AnEvictedValueLivesWhileItIsUsed) {
  Cache c({.max_entries = 1, .max_bytes = 100});
  const auto held = c.Insert("a", V(7), 1);
  c.Insert("b", V(8), 1);
  EXPECT_FALSE(c.Get("a"));
  EXPECT_EQ(*held, 7);
  EXPECT_EQ(held.use_count(), 1);  // the cache let go of it
}

TEST(LruCache, OnEvictRunsWithoutTheLockHeld) {
  Cache* self = nullptr;
  int seen = 0;
  Cache c({.max_entries = 1, .max_bytes = 100}, [&](const std::string&, const std::shared_ptr<int>&) {
    seen += self->stats().entries;  // would deadlock if the lock were held
  });
  self = &c;
  c.Insert("a", V(1), 1);
  c.Insert("b", V(2), 1);
  EXPECT_EQ(seen, 1);
}

TEST(LruCache, ManyThreadsStayWithinTheLimits) {
  std::atomic<int> evictions{0};
  Cache c({.max_entries = 8, .max_bytes = 64},
          [&](const std::string&, const std::shared_ptr<int>&) { evictions++; });
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 2000; ++i) {
        const std::string key = std::to_string((i * 7 + t) % 32);
        if (!c.Get(key)) c.Insert(key, V(i), 4 + i % 8);
      }
    });
  }
  for (auto& th : threads) th.join();
  const LruStats s = c.stats();
  EXPECT_LE(s.entries, 8u);
  EXPECT_LE(s.bytes, 64u);
  EXPECT_EQ(s.evictions, static_cast<size_t>(evictions.load()));
  EXPECT_GT(s.evictions, 0u);
}

}  // namespace
}  // namespace cellplan::cache
