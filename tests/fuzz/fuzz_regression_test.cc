// Replays every saved fuzz input (seeds and the crashes the fuzzers found) through its decoder, so
// a fixed crash stays fixed in the ordinary test run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "tests/fuzz/decoders.h"

namespace cellplan::fuzz {
namespace {

namespace fs = std::filesystem;

class FuzzRegression : public ::testing::TestWithParam<Target> {};

TEST_P(FuzzRegression, EverySavedInputDecodesWithoutCrashing) {
  const fs::path dir = fs::path(CELLPLAN_SOURCE_DIR) / "tests/fuzz/corpus" / GetParam().name;
  ASSERT_TRUE(fs::is_directory(dir)) << dir << " is missing: every target keeps a seed corpus";
  int replayed = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    SCOPED_TRACE(entry.path().string());
    GetParam().decode(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    ++replayed;
  }
  EXPECT_GT(replayed, 0);
}

INSTANTIATE_TEST_SUITE_P(AllDecoders, FuzzRegression, ::testing::ValuesIn(Targets()),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace cellplan::fuzz
