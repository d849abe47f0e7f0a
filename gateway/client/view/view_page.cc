#include "gateway/client/view/view_page.h"

#include <nlohmann/json.hpp>
#include <string_view>

#include "gateway/client/view/view_assets.h"

namespace cellplan::client::view {
namespace {

// Replaces the one occurrence of `marker` in `page` (the template is ours: a missing marker is a
// build mistake, caught by the page tests).
void Fill(std::string* page, std::string_view marker, std::string_view text) {
  const size_t at = page->find(marker);
  if (at != std::string::npos) page->replace(at, marker.size(), text);
}

// Inside <script>, "</" could close the element early; "<\/" means the same in JSON and JS strings.
std::string ScriptSafe(std::string text) {
  for (size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3)) {
    text.replace(at, 2, "<\\/");
  }
  return text;
}

}  // namespace

std::string RenderViewPage(const nlohmann::json& view_data) {
  std::string page(ViewPageTemplate());
  // Data last: it is the largest and must not be searched for the other markers.
  Fill(&page, "/*@THREE_JS@*/", ThreeJs());
  Fill(&page, "/*@ORBIT_CONTROLS_JS@*/", OrbitControlsJs());
  Fill(&page, "/*@APP_JS@*/", ViewAppScript());
  Fill(&page, "/*@VIEW_DATA@*/", ScriptSafe(view_data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)));
  return page;
}

}  // namespace cellplan::client::view
