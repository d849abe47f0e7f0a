#pragma once
// Writing one output file of the client (plan.json, URScript, a page, keys).
#include <string>

namespace cellplan::client::cli {

// Writes `text` to `path` (replacing it); false after printing "cannot write PATH" on stderr.
bool WriteFile(const std::string& path, const std::string& text);

}  // namespace cellplan::client::cli
