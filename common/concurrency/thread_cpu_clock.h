#pragma once
// A std::chrono clock of the calling thread's CPU time (CLOCK_THREAD_CPUTIME_ID). A safety-net
// budget on it does not shrink when the machine is loaded, so work bounded by counts and guarded by
// such a budget gives the same result on a busy machine as on an idle one.
#include <time.h>

#include <chrono>

namespace cellplan::concurrency {

struct ThreadCpuClock {
  using duration = std::chrono::nanoseconds;
  using rep = duration::rep;
  using period = duration::period;
  using time_point = std::chrono::time_point<ThreadCpuClock>;
  static constexpr bool is_steady = true;

  static time_point now() noexcept {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return time_point(duration(static_cast<rep>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec));
  }
};

}  // namespace cellplan::concurrency
