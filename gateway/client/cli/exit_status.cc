#include "gateway/client/cli/exit_status.h"

#include <cstdio>
#include <string>

namespace cellplan::client::cli {

int ExitCodeFor(const Status& s) {
  switch (s.code) {
    case StatusCode::kOk: return kExitOk;
    case StatusCode::kInvalidArgument: return kExitBadInput;
    case StatusCode::kResourceExhausted: return kExitTooLarge;
    case StatusCode::kUnavailable:
    case StatusCode::kDeadlineExceeded: return kExitUnavailable;
    default: return kExitOther;
  }
}

void PrintError(const Status& s) {
  std::fprintf(stderr, "cellplan: error: %s%s%s [%s]\n", s.message.c_str(),
               s.field.empty() ? "" : " (field ", s.field.empty() ? "" : (s.field + ")").c_str(),
               StatusCodeName(s.code));
}

}  // namespace cellplan::client::cli
