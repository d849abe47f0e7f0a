#pragma once
// The one task pool of cellplan: the gateway's per-plan fan-out of service calls, the IK
// service's per-workpiece solving and the path service's per-segment planning all run on it.
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace cellplan::concurrency {

// Threads are started on demand, up to `max_threads`, and stay until the pool is destroyed.
//
// Thread model: Submit may be called from any thread, also from a job. Jobs run on the pool's
// threads, in submission order, any number at once. The destructor drops the jobs still queued
// (their results are no longer wanted) and joins the running ones, so a job must end by itself
// (each is bounded by a deadline); it must not be called from one of the pool's jobs.
class TaskPool {
 public:
  explicit TaskPool(int max_threads);
  ~TaskPool();
  TaskPool(const TaskPool&) = delete;
  TaskPool& operator=(const TaskPool&) = delete;

  void Submit(std::function<void()> job);

 private:
  void Loop();

  const int max_threads_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;  // guarded by mu_
  std::vector<std::thread> threads_;        // guarded by mu_
  int idle_ = 0;                            // guarded by mu_
  bool stop_ = false;                       // guarded by mu_
};

// Runs body(0) ... body(n - 1) on `threads` threads (the caller's included; at most n), each index
// once, and returns when all are done. The first exception a body throws is rethrown here; the
// indices not yet started are then skipped. Bodies run concurrently: each must touch only what
// is its own (e.g. a pre-allocated slot per index) or guard what it shares.
void ParallelFor(int n, int threads, const std::function<void(int)>& body);

}  // namespace cellplan::concurrency
