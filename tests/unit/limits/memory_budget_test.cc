// MemoryBudget: reservations add up, release on destruction, and what does not fit is refused
// with RESOURCE_EXHAUSTED naming the setting; estimates saturate instead of wrapping.
#include <gtest/gtest.h>

#include <limits>
#include <thread>
#include <vector>

#include "common/limits/memory_budget.h"

namespace cellplan::limits {
namespace {

TEST(MemoryBudget, ReservesReleasesAndRefuses) {
  MemoryBudget b(10 << 20, "CELLPLAN_X_MAX_MEMORY_MB");
  {
    Reservation r = b.Reserve(6 << 20, "a matrix");
    EXPECT_EQ(b.used_bytes(), 6u << 20);
    Reservation r2;
    const Status s = b.TryReserve(5 << 20, "another matrix", &r2);
    EXPECT_EQ(s.code, StatusCode::kResourceExhausted);
    EXPECT_NE(s.message.find("another matrix needs 5.0 MiB"), std::string::npos) << s.message;
    EXPECT_NE(s.message.find("CELLPLAN_X_MAX_MEMORY_MB is 10.0 MiB"), std::string::npos) << s.message;
    EXPECT_EQ(r2.bytes(), 0u);
    EXPECT_EQ(b.used_bytes(), 6u << 20);  // a refusal holds nothing
    Reservation moved = std::move(r);
    EXPECT_EQ(b.used_bytes(), 6u << 20);
    EXPECT_TRUE(b.TryReserve(4 << 20, "the rest", &r2).ok());
    EXPECT_EQ(b.used_bytes(), 10u << 20);
  }
  EXPECT_EQ(b.used_bytes(), 0u);
  try {
    b.Reserve(11 << 20, "too much");
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kResourceExhausted);
  }
}

TEST(MemoryBudget, UnlimitedCountsButNeverRefuses) {
  MemoryBudget b;
  Reservation r = b.Reserve(std::numeric_limits<uint64_t>::max() / 2, "huge");
  EXPECT_EQ(b.used_bytes(), std::numeric_limits<uint64_t>::max() / 2);
  r.Release();
  EXPECT_EQ(b.used_bytes(), 0u);
}

TEST(MemoryBudget, ConcurrentReservationsNeverExceedTheLimit) {
  MemoryBudget b(1000);
  std::vector<std::thread> team;
  std::atomic<int> granted{0};
  std::vector<Reservation> kept(8);
  for (int t = 0; t < 8; ++t) {
    team.emplace_back([&, t] {
      Reservation r;
      if (b.TryReserve(300, "x", &r).ok()) {
        ++granted;
        kept[t] = std::move(r);
      }
    });
  }
  for (auto& t : team) t.join();
  EXPECT_EQ(granted.load(), 3);
  EXPECT_EQ(b.used_bytes(), 900u);
}

TEST(MemoryBudget, EstimatesSaturate) {
  const uint64_t max = std::numeric_limits<uint64_t>::max();
  EXPECT_EQ(SatMul(max / 2, 3), max);
  EXPECT_EQ(SatMul(0, max), 0u);
  EXPECT_EQ(SatAdd(max - 1, 5), max);
  EXPECT_EQ(SatMul(1000, 1000), 1000000u);
}

}  // namespace
}  // namespace cellplan::limits
