#include "services/path/lib/cache_dir.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <system_error>
#include <vector>

namespace cellplan::path {

namespace fs = std::filesystem;

int BoundCacheDir(const std::string& dir, const std::string& keep, const CacheDirLimits& limits) {
  struct File {
    fs::path path;
    fs::file_time_type written;
    uintmax_t bytes;
  };
  std::vector<File> files;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind("roadmap-", 0) != 0 || name.size() < 4 ||
        name.compare(name.size() - 4, 4, ".bin") != 0) {
      continue;
    }
    std::error_code e1, e2;
    const auto written = fs::last_write_time(it->path(), e1);
    const auto bytes = fs::file_size(it->path(), e2);
    if (!e1 && !e2) files.push_back({it->path(), written, bytes});
  }
  std::sort(files.begin(), files.end(),
            [](const File& a, const File& b) { return a.written > b.written; });  // newest first
  uintmax_t total = 0;
  size_t count = 0;
  int deleted = 0;
  const fs::path kept = fs::path(keep).lexically_normal();
  const auto is_kept = [&](const File& f) { return !keep.empty() && f.path.lexically_normal() == kept; };
  for (const File& f : files) {  // the kept file takes its share first
    if (is_kept(f)) {
      total += f.bytes;
      ++count;
    }
  }
  for (const File& f : files) {
    if (is_kept(f)) continue;
    if (count + 1 <= limits.max_files && total + f.bytes <= limits.max_bytes) {
      total += f.bytes;
      ++count;
      continue;
    }
    std::error_code e;
    if (fs::remove(f.path, e)) {
      ++deleted;
      spdlog::info("roadmap cache: removed {} ({} bytes) to stay within {} files / {} MiB",
                   f.path.string(), f.bytes, limits.max_files, limits.max_bytes >> 20);
    }
  }
  return deleted;
}

}  // namespace cellplan::path
