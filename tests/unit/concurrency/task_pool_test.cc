#include "common/concurrency/task_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace cellplan::concurrency {
namespace {

TEST(ParallelFor, RunsEveryIndexOnceOnUpToTheGivenThreads) {
  std::vector<std::atomic<int>> hits(200);
  std::mutex mu;
  std::set<std::thread::id> threads;
  ParallelFor(200, 4, [&](int i) {
    hits[i]++;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    std::lock_guard<std::mutex> lock(mu);
    threads.insert(std::this_thread::get_id());
  });
  for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
  EXPECT_LE(threads.size(), 4u);
  EXPECT_GE(threads.size(), 2u);
  EXPECT_TRUE(threads.count(std::this_thread::get_id()));  // the caller works too
}

TEST(ParallelFor, OneThreadOrNothingToDoRunsOnTheCaller) {
  std::vector<std::thread::id> ids;
  ParallelFor(3, 1, [&](int) { ids.push_back(std::this_thread::get_id()); });
  EXPECT_EQ(ids, std::vector<std::thread::id>(3, std::this_thread::get_id()));
  ParallelFor(0, 8, [&](int) { FAIL() << "no index"; });
}

TEST(ParallelFor, TheFirstErrorIsRethrownAndTheRestSkipped) {
  std::atomic<int> ran{0};
  EXPECT_THROW(ParallelFor(1000, 3,
                           [&](int i) {
                             ran++;
                             if (i == 5) throw std::runtime_error("index 5");
                             std::this_thread::sleep_for(std::chrono::microseconds(100));
                           }),
               std::runtime_error);
  EXPECT_LT(ran.load(), 1000);
}

TEST(TaskPool, StartsThreadsOnDemandForABurst) {
  std::atomic<int> in_flight{0}, most{0};
  {
    TaskPool pool(4);
    for (int i = 0; i < 8; ++i) {
      pool.Submit([&] {
        const int now = ++in_flight;
        for (int seen = most.load(); now > seen && !most.compare_exchange_weak(seen, now);) {
        }
        // Held until four run at once (or 10 s: then too few threads were started).
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (most.load() < 4 && std::chrono::steady_clock::now() < until)
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        --in_flight;
      });
    }
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (most.load() < 4 && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }  // joins the running jobs; the queued ones may be dropped
  EXPECT_EQ(most.load(), 4);  // never more than max_threads, and that many for a burst
}

TEST(TaskPool, DestroyingItDropsQueuedJobsAndJoinsRunningOnes) {
  std::atomic<int> started{0}, finished{0};
  {
    TaskPool pool(1);
    for (int i = 0; i < 5; ++i) {
      pool.Submit([&] {
        started++;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        finished++;
      });
    }
    while (started.load() == 0) std::this_thread::yield();
  }
  EXPECT_EQ(started.load(), finished.load());  // whatever ran, ran to its end
  EXPECT_LT(started.load(), 5);
}

}  // namespace
}  // namespace cellplan::concurrency
