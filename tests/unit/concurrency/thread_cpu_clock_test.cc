// The thread CPU clock counts work, not waiting: a smoothing safety net on it is not cut by load.
#include "common/concurrency/thread_cpu_clock.h"

#include <gtest/gtest.h>

#include <thread>

namespace cellplan::concurrency {
namespace {

using namespace std::chrono_literals;

TEST(ThreadCpuClock, SleepingCostsNoCpuTime) {
  const auto t0 = ThreadCpuClock::now();
  std::this_thread::sleep_for(100ms);
  EXPECT_LT(ThreadCpuClock::now() - t0, 20ms);
}

TEST(ThreadCpuClock, WorkAdvancesItMonotonically) {
  auto prev = ThreadCpuClock::now();
  const auto t0 = prev;
  volatile double sink = 0;
  while (ThreadCpuClock::now() - t0 < 20ms) {
    for (int i = 0; i < 10000; ++i) sink = sink + 1e-9 * i;
    const auto t = ThreadCpuClock::now();
    ASSERT_GE(t, prev);
    prev = t;
  }
  EXPECT_GE(prev - t0, 20ms);
}

// Another thread's work is not this thread's time.
TEST(ThreadCpuClock, CountsOnlyTheCallingThread) {
  const auto t0 = ThreadCpuClock::now();
  std::thread busy([] {
    const auto b0 = ThreadCpuClock::now();
    volatile double sink = 0;
    while (ThreadCpuClock::now() - b0 < 50ms) sink = sink + 1;
  });
  busy.join();
  EXPECT_LT(ThreadCpuClock::now() - t0, 20ms);
}

}  // namespace
}  // namespace cellplan::concurrency
