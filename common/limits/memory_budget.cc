#include "common/limits/memory_budget.h"

#include <cstdio>
#include <limits>

namespace cellplan::limits {
namespace {

std::string MiB(uint64_t bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
  return buf;
}

}  // namespace

Reservation::Reservation(Reservation&& o) noexcept : used_(std::move(o.used_)), bytes_(o.bytes_) {
  o.bytes_ = 0;
}

Reservation& Reservation::operator=(Reservation&& o) noexcept {
  if (this != &o) {
    Release();
    used_ = std::move(o.used_);
    bytes_ = o.bytes_;
    o.bytes_ = 0;
  }
  return *this;
}

void Reservation::Release() {
  if (used_ && bytes_ > 0) used_->fetch_sub(bytes_);
  bytes_ = 0;
  used_.reset();
}

MemoryBudget::MemoryBudget(uint64_t limit_bytes, std::string setting)
    : limit_(limit_bytes), setting_(std::move(setting)), used_(std::make_shared<std::atomic<uint64_t>>(0)) {}

Status MemoryBudget::TryReserve(uint64_t bytes, const std::string& what, Reservation* out) {
  uint64_t used = used_->load();
  for (;;) {
    const uint64_t next = SatAdd(used, bytes);
    if (limit_ > 0 && next > limit_) {
      return {StatusCode::kResourceExhausted,
              what + " needs " + MiB(bytes) + "; the memory budget " + setting_ + " is " + MiB(limit_) +
                  " with " + MiB(used) + " in use",
              ""};
    }
    if (used_->compare_exchange_weak(used, next)) break;
  }
  *out = Reservation(used_, bytes);
  return Status::Ok();
}

Reservation MemoryBudget::Reserve(uint64_t bytes, const std::string& what) {
  Reservation r;
  const Status s = TryReserve(bytes, what, &r);
  if (!s.ok()) throw StatusError(s);
  return r;
}

uint64_t SatMul(uint64_t a, uint64_t b) {
  if (a != 0 && b > std::numeric_limits<uint64_t>::max() / a) return std::numeric_limits<uint64_t>::max();
  return a * b;
}

uint64_t SatAdd(uint64_t a, uint64_t b) {
  return a > std::numeric_limits<uint64_t>::max() - b ? std::numeric_limits<uint64_t>::max() : a + b;
}

}  // namespace cellplan::limits
