#include "gateway/client/cli/write_file.h"

#include <cstdio>
#include <fstream>

namespace cellplan::client::cli {

bool WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) {
    std::fprintf(stderr, "cellplan: error: cannot write %s\n", path.c_str());
    return false;
  }
  return true;
}

}  // namespace cellplan::client::cli
