#pragma once
// The self-contained viewer page: one HTML file with three.js, the viewer's script and the view data
// inlined, so it opens from disk in a browser with no server and no network.
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace cellplan::client::view {

// `view_data` is ViewData::doc. The page reads it from a <script type="application/json"> element.
std::string RenderViewPage(const nlohmann::json& view_data);

}  // namespace cellplan::client::view
