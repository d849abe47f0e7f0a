#include "common/concurrency/task_pool.h"

#include <algorithm>
#include <atomic>
#include <exception>

namespace cellplan::concurrency {

TaskPool::TaskPool(int max_threads) : max_threads_(std::max(1, max_threads)) {}

TaskPool::~TaskPool() {
  std::vector<std::thread> threads;
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
    jobs_.clear();
    threads.swap(threads_);
  }
  cv_.notify_all();
  for (auto& t : threads) t.join();
}

void TaskPool::Submit(std::function<void()> job) {
  std::lock_guard<std::mutex> lock(mu_);
  if (stop_) return;
  jobs_.push_back(std::move(job));
  // Idle threads count as idle until they wake, so compare with the queue: a burst of jobs
  // submitted faster than one idle thread wakes must still start threads, or it runs serially.
  if (jobs_.size() > static_cast<size_t>(idle_) && static_cast<int>(threads_.size()) < max_threads_)
    threads_.emplace_back([this] { Loop(); });
  cv_.notify_one();
}

void TaskPool::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    ++idle_;
    cv_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
    --idle_;
    if (stop_) return;
    auto job = std::move(jobs_.front());
    jobs_.pop_front();
    lock.unlock();
    job();
    lock.lock();
  }
}

void ParallelFor(int n, int threads, const std::function<void(int)>& body) {
  if (n <= 0) return;
  threads = std::clamp(threads, 1, n);
  std::atomic<int> next{0};
  std::mutex error_mu;
  std::exception_ptr error;
  const auto work = [&] {
    try {
      for (int i = next++; i < n; i = next++) body(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mu);
      if (!error) error = std::current_exception();
      next = n;
    }
  };
  if (threads == 1) {
    work();
  } else {
    // A helper still queued when the caller's own loop has run out has nothing left to do: the
    // pool's destructor drops it and joins the ones that are running.
    TaskPool pool(threads - 1);
    for (int t = 1; t < threads; ++t) pool.Submit(work);
    work();
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace cellplan::concurrency
