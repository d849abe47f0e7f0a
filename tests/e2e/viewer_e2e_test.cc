// `cellplan plan --view` and `cellplan view` through the real processes, the page rendered in
// headless Chromium (tests/e2e/viewer/render_viewer.py, DevTools protocol, SwiftShader WebGL): no
// console errors, the canvas drawn, the robot moving between t = 0 and t = T/2, one row per segment.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/e2e/cluster.h"

namespace cellplan::e2e {
namespace {

using nlohmann::json;

// A workpiece at the table's far corner, 1.07 m out: the plan reports it unreachable, the page marks it.
const char* kFarWorkpiece = R"(  - id: faraway
    symmetry: 1
    grasp_poses:
      - [1, 0, 0, 0.95, 0, -1, 0, -0.5, 0, 0, -1, 0.01, 0, 0, 0, 1]
    putaway_poses:
      - [1, 0, 0, 0.35, 0, -1, 0, 0.2, 0, 0, -1, 0.06, 0, 0, 0, 1]
)";

json RenderPage(const std::string& html, const std::string& out_dir) {
  const RunResult r = RunProcess({"/usr/bin/python3", SourceDir() + "/tests/e2e/viewer/render_viewer.py",
                                  "--html", html, "--out-dir", out_dir, "--hover", "camera_mast",
                                  "--hover", "faraway"},
                                 std::chrono::seconds(120));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  try {
    return json::parse(r.out);
  } catch (const json::exception& e) {
    ADD_FAILURE() << "render_viewer.py printed no JSON: " << r.out << r.err;
    return json::object();
  }
}

TEST(ViewerE2E, PlanPageRendersAndPlaysInHeadlessChromium) {
  Cluster cluster;
  ASSERT_TRUE(cluster.started()) << cluster.launch_log();
  const std::string dir = MakeTempDir("cellplan-viewer");
  const RunResult gen = cluster.Client({"gen-task", "--workpieces", "4", "--seed", "31", "--format", "yaml"});
  ASSERT_EQ(gen.exit_code, 0) << gen.err;
  ASSERT_EQ(gen.out.find("precedence"), std::string::npos);
  const std::string task = dir + "/task.yaml", plan = dir + "/plan.json", html = dir + "/plan.html";
  WriteFile(task, gen.out + kFarWorkpiece);
  const std::string cell = SourceDir() + "/deploy/demo/cell.yaml";
  const RunResult p = cluster.Client({"plan", "--cell", cell, "--task", task, "--out", plan, "--view", html,
                                      "--deadline-ms", "60000"},
                                     std::chrono::seconds(90));
  ASSERT_EQ(p.exit_code, 3) << "expected PARTIAL (one unreachable workpiece)\n" << p.out << p.err;
  const json plan_json = json::parse(ReadFile(plan));
  const size_t k = plan_json["segments"].size();
  ASSERT_EQ(k, 2u * 4 + 1);
  ASSERT_TRUE(std::filesystem::exists(html));

  // `cellplan view` writes the same page from plan.json.
  const std::string html2 = dir + "/view.html";
  const RunResult v = cluster.Client({"view", plan, "--cell", cell, "--task", task, "-o", html2});
  ASSERT_EQ(v.exit_code, 0) << v.err;
  const auto size = std::filesystem::file_size(html2);
  EXPECT_GT(size, 800u * 1000);  // three.js alone is 0.85 MB
  EXPECT_LT(size, 15u * 1000 * 1000);
  EXPECT_TRUE(ReadFile(html) == ReadFile(html2)) << "plan --view and view wrote different pages";

  // Screenshots land in the build tree for a human to look at.
  const std::string shots = BinDir() + "/../viewer_e2e";
  const json r = RenderPage(html, shots);
  ASSERT_TRUE(r.value("ready", false)) << r.dump(1);
  EXPECT_TRUE(r["errors"].empty()) << r["errors"].dump(1);
  EXPECT_TRUE(r["page_errors"].empty()) << r["page_errors"].dump(1);
  EXPECT_EQ(r["segment_count"].get<size_t>(), k);
  EXPECT_EQ(r["segment_rows"].get<size_t>(), k);
  EXPECT_EQ(r["workpiece_rows"].get<int>(), 5);
  EXPECT_EQ(r["unreachable_rows"].get<int>(), 1);
  // The cell fills a good part of the canvas (a blank WebGL canvas would be all clear colour).
  EXPECT_GT(r["drawn_fraction_t0"].get<double>(), 0.2) << r.dump(1);
  EXPECT_GT(r["drawn_fraction_half"].get<double>(), 0.2);
  // Only the robot and what it carries move (trace and targets hidden): at T/2 it is elsewhere.
  const int canvas_pixels = r["canvas_size"][0].get<int>() * r["canvas_size"][1].get<int>();
  EXPECT_GT(r["changed_pixels"].get<int>(), canvas_pixels / 200) << r.dump(1);
  EXPECT_EQ(r["state_half"]["currentRows"].get<int>(), 1);
  // Hovering names the obstacle, and says why a workpiece is unreachable.
  EXPECT_EQ(r["hover"]["camera_mast"], "obstacle camera_mast");
  const std::string why = r["hover"]["faraway"].is_string() ? r["hover"]["faraway"].get<std::string>() : "";
  EXPECT_NE(why.find("faraway: UNREACHABLE"), std::string::npos) << r["hover"].dump();
  std::string reason;
  for (const auto& u : plan_json["unreachable"])
    if (u["workpiece"] == "faraway") reason = u["reason"];
  EXPECT_FALSE(reason.empty());
  EXPECT_NE(why.find(reason), std::string::npos) << why;
  // Clicking a row jumps to that segment and highlights it.
  EXPECT_EQ(r["state_after_click"]["segment"], r["clicked_row"]);
  EXPECT_EQ(r["state_after_click"]["currentRows"].get<int>(), 1);
}

}  // namespace
}  // namespace cellplan::e2e
