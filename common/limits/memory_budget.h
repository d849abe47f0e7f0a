#pragma once
// A process-wide budget for the large allocations a service plans (request-size estimates, cost
// matrices, replies, roadmaps, caches). Work is admitted by reserving its estimate first; what
// would exceed the budget is refused with RESOURCE_EXHAUSTED naming the limit, before the
// allocation is made, so the service answers instead of being killed by the OOM killer.
//
// Thread model: MemoryBudget is thread-safe (one atomic counter); a Reservation belongs to the
// thread or object that holds it and releases its bytes when destroyed.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "common/status/status.h"

namespace cellplan::limits {

class MemoryBudget;

// Bytes held against a MemoryBudget; movable, released on destruction (or Release()).
class Reservation {
 public:
  Reservation() = default;
  Reservation(Reservation&& o) noexcept;
  Reservation& operator=(Reservation&& o) noexcept;
  Reservation(const Reservation&) = delete;
  Reservation& operator=(const Reservation&) = delete;
  ~Reservation() { Release(); }
  void Release();
  uint64_t bytes() const { return bytes_; }

 private:
  friend class MemoryBudget;
  Reservation(std::shared_ptr<std::atomic<uint64_t>> used, uint64_t bytes)
      : used_(std::move(used)), bytes_(bytes) {}
  std::shared_ptr<std::atomic<uint64_t>> used_;  // shared: a reservation may outlive its budget
  uint64_t bytes_ = 0;
};

class MemoryBudget {
 public:
  // `limit_bytes` 0 = unlimited (nothing is refused, everything is still counted).
  // `setting` names where the limit comes from, for error messages ("CELLPLAN_SEQ_MAX_MEMORY_MB").
  explicit MemoryBudget(uint64_t limit_bytes = 0, std::string setting = "max memory");

  // Reserves `bytes` for `what` ("the cost matrix of 5000 put-down nodes"), or throws StatusError
  // RESOURCE_EXHAUSTED: "<what> needs N MiB; <setting> = L MiB with U MiB in use".
  Reservation Reserve(uint64_t bytes, const std::string& what);
  // The same as a Status; *out holds the bytes when OK.
  Status TryReserve(uint64_t bytes, const std::string& what, Reservation* out);

  uint64_t limit_bytes() const { return limit_; }
  uint64_t used_bytes() const { return used_->load(); }
  const std::string& setting() const { return setting_; }

 private:
  uint64_t limit_;
  std::string setting_;
  std::shared_ptr<std::atomic<uint64_t>> used_;
};

// Saturating arithmetic for size estimates (a hostile count must not wrap around to a small one).
uint64_t SatMul(uint64_t a, uint64_t b);
uint64_t SatAdd(uint64_t a, uint64_t b);

}  // namespace cellplan::limits
