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
  ASSERT_EQ(k, 6u * 4 + 1);  // 2N+1 transfers and each pick's approach and retreat (issue #15)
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

// An ASCII STL box of the given edges, centred at the origin (12 triangles).
std::string BoxStl(double x, double y, double z) {
  const double h[3] = {x / 2, y / 2, z / 2};
  auto v = [&](int i) {
    return std::to_string((i & 1 ? 1 : -1) * h[0]) + " " + std::to_string((i & 2 ? 1 : -1) * h[1]) + " " +
           std::to_string((i & 4 ? 1 : -1) * h[2]);
  };
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  std::string s = "solid box\n";
  for (const auto& f : faces) {
    s += " facet normal 0 0 0\n  outer loop\n";
    for (int k : f) s += "   vertex " + v(k) + "\n";
    s += "  endloop\n endfacet\n";
  }
  return s + "endsolid box\n";
}

// The same plan viewed in the capsule demo cell (tests/data/cells/demo_capsules.yaml) and in a copy with a link mesh for the forearm and a mesh
// obstacle: the page draws the meshes (more of the canvas covered), and the geometry toggle, enabled
// by the link mesh, switches without errors. (With STL link meshes the checker uses the meshes too,
// so both settings draw the same forearm until a cell gives visual and collision geometry apart.)
TEST(ViewerE2E, MeshesAndTheGeometryToggleRender) {
  Cluster cluster;
  ASSERT_TRUE(cluster.started()) << cluster.launch_log();
  const std::string dir = MakeTempDir("cellplan-viewer-mesh");
  const RunResult gen = cluster.Client({"gen-task", "--workpieces", "2", "--seed", "32", "--format", "yaml"});
  ASSERT_EQ(gen.exit_code, 0) << gen.err;
  const std::string task = dir + "/task.yaml", plan = dir + "/plan.json", html = dir + "/plan.html";
  WriteFile(task, gen.out);
  // The capsule preset on purpose: link meshes added to a robot without meshes are what toggles
  // (the demo cell's real UR5 has its URDF meshes already).
  const std::string demo = SourceDir() + "/tests/data/cells/demo_capsules.yaml";
  const RunResult p = cluster.Client({"plan", "--cell", demo, "--task", task, "--out", plan}, std::chrono::seconds(90));
  ASSERT_EQ(p.exit_code, 0) << p.out << p.err;

  std::string cell = ReadFile(demo);
  const auto insert_after = [&](const std::string& key, const std::string& text) {
    const size_t at = cell.find(key);
    ASSERT_NE(at, std::string::npos) << key;
    cell.insert(at + key.size(), text);
  };
  // A fat forearm mesh (it reads well against the thin capsules) and a scanner box beside the robot.
  insert_after("robot:\n", "  link_meshes:\n    - {link: 3, path: forearm.stl, offset: {xyz: [-0.2, 0, 0.1]}}\n");
  insert_after("obstacles:\n", "  - name: scanner\n    mesh: {path: scanner.stl}\n    pose: {xyz: [0.05, 0.5, 0.2]}\n");
  WriteFile(dir + "/cell.yaml", cell);
  WriteFile(dir + "/forearm.stl", BoxStl(0.42, 0.14, 0.14));
  WriteFile(dir + "/scanner.stl", BoxStl(0.2, 0.2, 0.4));
  const RunResult v = cluster.Client({"view", plan, "--cell", dir + "/cell.yaml", "--task", task, "-o", html});
  ASSERT_EQ(v.exit_code, 0) << v.err;
  const std::string plain = dir + "/plain.html";
  ASSERT_EQ(cluster.Client({"view", plan, "--cell", demo, "--task", task, "-o", plain}).exit_code, 0);

  const json base = RenderPage(plain, BinDir() + "/../viewer_e2e_plain");
  ASSERT_TRUE(base.value("ready", false)) << base.dump(1);
  EXPECT_FALSE(base["visual_enabled"].get<bool>());  // no link meshes: nothing to toggle to
  const json r = RenderPage(html, BinDir() + "/../viewer_e2e_meshes");
  ASSERT_TRUE(r.value("ready", false)) << r.dump(1);
  EXPECT_TRUE(r["errors"].empty()) << r["errors"].dump(1);
  EXPECT_TRUE(r["page_errors"].empty()) << r["page_errors"].dump(1);
  ASSERT_TRUE(r["visual_enabled"].get<bool>());
  EXPECT_TRUE(r.contains("visual_changed_pixels"));
  // The scanner and the fat forearm cover more of the canvas than the capsule alone (same camera:
  // the framing follows the trajectory and the workpieces, not the obstacles).
  EXPECT_GT(r["drawn_fraction_half"].get<double>(), base["drawn_fraction_half"].get<double>() + 0.004)
      << r.dump(1) << base.dump(1);
  EXPECT_GT(r["changed_pixels"].get<int>(), 300);
}

}  // namespace
}  // namespace cellplan::e2e
