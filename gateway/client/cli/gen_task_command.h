#pragma once
// `cellplan gen-task --workpieces N --seed S [--format yaml|txt] [--out FILE]`: a random task for
// the demo cell (the generator itself is gateway/client/gen_task.h).
#include <cstdint>
#include <string>

namespace cellplan::client::cli {

// `format` "txt" or "yaml"; `out` empty: standard output. Returns the exit code.
// `layout`: "grid" or "random" (GenTaskOptions::layout).
int RunGenTask(int n, uint64_t seed, const std::string& format, const std::string& out,
               const std::string& layout = "grid");

}  // namespace cellplan::client::cli
