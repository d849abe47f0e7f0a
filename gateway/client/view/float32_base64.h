#pragma once
// Base64 of float32 values, little-endian: how the viewer data embeds its large arrays (the page
// decodes them into typed arrays); the way back is for tests.
#include <string>
#include <vector>

namespace cellplan::client::view {

std::string Float32Base64(const std::vector<float>& values);
std::vector<float> Float32FromBase64(const std::string& text);  // skips non-alphabet characters

}  // namespace cellplan::client::view
