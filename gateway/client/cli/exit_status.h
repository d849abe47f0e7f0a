#pragma once
// How an outcome reaches the shell: the `cellplan` exit codes and the one error line on stderr.
#include "common/status/status.h"

namespace cellplan::client::cli {

// 0 complete, 3 PARTIAL, 2 bad input, 4 unavailable or deadline passed, 5 request over a
// documented cap or a service's memory budget (RESOURCE_EXHAUSTED), 1 other errors.
inline constexpr int kExitOk = 0, kExitOther = 1, kExitBadInput = 2, kExitPartial = 3,
                     kExitUnavailable = 4, kExitTooLarge = 5;

int ExitCodeFor(const Status& s);

// "cellplan: error: MESSAGE (field FIELD) [CODE]" on stderr.
void PrintError(const Status& s);

}  // namespace cellplan::client::cli
