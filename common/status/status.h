#pragma once
// The error model shared by every library: a gRPC-style code, a message that says what and why,
// and the path of the offending input field. Libraries throw StatusError on bad input; the RPC
// layer turns it into a reply.
#include <stdexcept>
#include <string>

namespace cellplan {

// Same numbers as cellplan.v1.StatusCode (and gRPC).
enum class StatusCode : int {
  kOk = 0,
  kCancelled = 1,
  kUnknown = 2,
  kInvalidArgument = 3,
  kDeadlineExceeded = 4,
  kNotFound = 5,
  kAlreadyExists = 6,
  kPermissionDenied = 7,
  kResourceExhausted = 8,
  kFailedPrecondition = 9,
  kAborted = 10,
  kOutOfRange = 11,
  kUnimplemented = 12,
  kInternal = 13,
  kUnavailable = 14,
  kDataLoss = 15,
  kUnauthenticated = 16,
};

const char* StatusCodeName(StatusCode code);

struct Status {
  StatusCode code = StatusCode::kOk;
  std::string message;
  std::string field;  // e.g. "workpieces[3].grasp_poses[0]"; empty when no one field is to blame

  bool ok() const { return code == StatusCode::kOk; }
  static Status Ok() { return {}; }
  // "INVALID_ARGUMENT: workpieces[3].grasp_poses[0]: rotation is not orthonormal"
  std::string ToString() const;
};

inline Status InvalidArgument(std::string field, std::string message) {
  return {StatusCode::kInvalidArgument, std::move(message), std::move(field)};
}

class StatusError : public std::runtime_error {
 public:
  explicit StatusError(Status status);
  const Status& status() const { return status_; }

 private:
  Status status_;
};

// Throws StatusError{kInvalidArgument, message, field}.
[[noreturn]] void ThrowInvalidArgument(std::string field, std::string message);

}  // namespace cellplan
