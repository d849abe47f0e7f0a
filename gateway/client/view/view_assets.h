#pragma once
// Files embedded at build time (embed_assets.cmake writes view_assets.cc).
#include <string_view>

namespace cellplan::client::view {

std::string_view ViewPageTemplate();  // viewer.html
std::string_view ViewAppScript();     // viewer.js
std::string_view ThreeJs();           // three.min.js (Debian libjs-three), MIT licence
std::string_view OrbitControlsJs();   // three.js examples/js/controls/OrbitControls.js

}  // namespace cellplan::client::view
