#pragma once
// The bound on the roadmap cache folder: the oldest roadmap files go first.
#include <cstddef>
#include <string>

namespace cellplan::path {

struct CacheDirLimits {
  size_t max_bytes = size_t{512} << 20;
  size_t max_files = 64;
};

// Deletes the least recently written "roadmap-*.bin" files of `dir` until the rest fit both
// limits; `keep` (the file just written) is never deleted. Other files are not touched. Errors (a
// file deleted meanwhile) are ignored. Returns the number of files deleted.
int BoundCacheDir(const std::string& dir, const std::string& keep, const CacheDirLimits& limits);

}  // namespace cellplan::path
