#include "common/config/cell_file.h"
#include "common/config/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/status/status.h"

namespace cellplan::config {
namespace {

const char* kMinimal = R"(robot:
  preset: ur5
gripper: {length: 0.15, open_width: 0.08, closed_width: 0.03}
obstacles:
  - name: table
    box: [1.6, 1.2, 0.05]
    pose: {xyz: [0.2, 0, -0.025]}
)";

// Expects INVALID_ARGUMENT whose field is `key` and whose message names the file and `line`.
void ExpectError(const std::string& yaml, const std::string& key, int line,
                 const std::string& why = "") {
  try {
    ParseCellYaml(yaml, "", "cell.yaml");
    ADD_FAILURE() << "no error, expected one at " << key;
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field, key) << e.what();
    EXPECT_NE(e.status().message.find("cell.yaml:" + std::to_string(line) + ":"), std::string::npos)
        << e.what();
    if (!why.empty()) EXPECT_NE(e.status().message.find(why), std::string::npos) << e.what();
  }
}

TEST(CellFile, LoadsTheDemoCellWithTheRealUr5) {
  const CellFile f = LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml");
  // The real UR5 from its URDF: chain, link geometry (mesh bytes embedded), the URDF's limits.
  EXPECT_EQ(f.robot.preset(), "");
  ASSERT_TRUE(f.robot.has_chain());
  EXPECT_EQ(f.robot.chain().joints_size(), 6);
  EXPECT_EQ(f.robot.chain().tip_link(), "tool0");
  ASSERT_EQ(f.robot.links_size(), 7);
  EXPECT_EQ(f.robot.links(0).name(), "base_link_inertia");
  EXPECT_EQ(f.robot.links(0).frame(), 0u);
  EXPECT_EQ(f.robot.links(6).frame(), 6u);
  EXPECT_FALSE(f.robot.links(3).collision(0).shape().mesh().stl().empty());
  EXPECT_TRUE(f.robot.links(3).collision(0).shape().mesh().path().empty());
  ASSERT_EQ(f.robot.joint_names_size(), 6);
  EXPECT_EQ(f.robot.joint_names(2), "elbow_joint");
  ASSERT_EQ(f.robot.limits_size(), 6);
  EXPECT_NEAR(f.robot.limits(2).upper(), M_PI, 1e-12);
  EXPECT_DOUBLE_EQ(f.robot.tcp_offset_z(), 0.15);
  ASSERT_EQ(f.cell.obstacles_size(), 5);
  EXPECT_EQ(f.cell.obstacles(3).name(), "post");
  EXPECT_DOUBLE_EQ(f.cell.obstacles(3).shape().box().z(), 0.35);
  // Row-major 4x4: the post's centre.
  EXPECT_DOUBLE_EQ(f.cell.obstacles(3).pose().m(3), 0.45);
  EXPECT_DOUBLE_EQ(f.cell.obstacles(3).pose().m(7), 0.02);
  EXPECT_DOUBLE_EQ(f.cell.obstacles(3).pose().m(11), 0.175);
  EXPECT_DOUBLE_EQ(f.cell.gripper().closed_width(), 0.03);
  ASSERT_EQ(f.cell.workpiece_types_size(), 1);
  EXPECT_EQ(f.cell.workpiece_types(0).name(), "box");
  // The pinned self-collision pairs, then the file's own pairs.
  bool base_table = false, adjacent = false;
  for (const auto& p : f.cell.allowed_collisions()) {
    base_table = base_table || (p.a() == "base_link_inertia" && p.b() == "table");
    adjacent = adjacent || (p.a() == "upper_arm_link" && p.b() == "forearm_link") ||
               (p.a() == "forearm_link" && p.b() == "upper_arm_link");
  }
  EXPECT_TRUE(base_table);
  EXPECT_TRUE(adjacent);
  EXPECT_DOUBLE_EQ(f.cell.safety_margin(), 0.005);
}

TEST(CellFile, TcpDefaultsToGripperLengthAndZeroMarginIsExplicit) {
  const CellFile f = ParseCellYaml(std::string(kMinimal) + "safety_margin: 0\n", "", "t");
  EXPECT_DOUBLE_EQ(f.robot.tcp_offset_z(), 0.15);
  EXPECT_TRUE(f.cell.no_safety_margin());
}

TEST(CellFile, PoseForms) {
  const std::string yaml = R"(robot:
  preset: ur5
  base_pose: [[1, 0, 0, 0.1], [0, 1, 0, 0.2], [0, 0, 1, 0.3], [0, 0, 0, 1]]
obstacles:
  - name: a
    sphere: {radius: 0.1}
    pose: {xyz: [1, 2, 3], rpy: [0, 0, 1.5707963267948966]}
  - name: b
    cylinder: {radius: 0.1, length: 0.2}
    pose: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.5, 0, 0, 0, 1]
)";
  const CellFile f = ParseCellYaml(yaml, "", "t");
  EXPECT_DOUBLE_EQ(f.robot.base_pose().m(7), 0.2);
  EXPECT_NEAR(f.cell.obstacles(0).pose().m(1), -1.0, 1e-12);  // Rz(90deg): R01 = -1
  EXPECT_DOUBLE_EQ(f.cell.obstacles(0).pose().m(11), 3);
  EXPECT_DOUBLE_EQ(f.cell.obstacles(1).pose().m(11), 0.5);
}

TEST(CellFile, UnknownKeyNamesKeyAndLine) {
  ExpectError(std::string(kMinimal) + "    colour: red\n", "obstacles[0].colour", 8, "unknown key");
  ExpectError("robot:\n  preset: ur5\n  presett: ur10\n", "robot.presett", 3, "unknown key");
  ExpectError("robot: {preset: ur5}\nobstacle: []\n", "obstacle", 2, "unknown key");
}

TEST(CellFile, BadValuesNameKeyAndLine) {
  std::string bad = kMinimal;
  bad.replace(bad.find("[1.6, 1.2, 0.05]"), 16, "[1.6, -1.2, 0.05]");
  ExpectError(bad, "obstacles[0].box[1]", 6, "> 0");
  ExpectError("robot:\n  preset: ur5\n  v_max: [1, 1, abc, 1, 1, 1]\n", "robot.v_max[2]", 3,
              "expected a number");
  ExpectError("robot:\n  preset: ur5\nobstacles:\n  - name: x\n    pose: {xyz: [0, 0, 0]}\n",
              "obstacles[0]", 4, "missing shape");
  ExpectError("robot:\n  preset: ur5\nobstacles:\n  - name: x\n    box: [1, 1, 1]\n"
              "    pose: [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n",
              "obstacles[0].pose", 6);
  ExpectError("robot:\n  preset: ur5\nsafety_margin: -0.1\n", "safety_margin", 3, ">= 0");
  ExpectError("robot:\n  preset: ur5\n  joint_limits: [[1, -1]]\n", "robot.joint_limits[0]", 3);
}

TEST(CellFile, ValidatorErrorsAreMappedBackToTheLine) {
  // Unknown preset and duplicate obstacle names are found by the shared proto validators.
  ExpectError("name: x\nrobot:\n  preset: ur7\n", "robot.preset", 3, "ur7");
  ExpectError(std::string(kMinimal) + "  - name: table\n    box: [1, 1, 1]\n", "obstacles[1].name",
              8, "duplicate");
}

TEST(CellFile, SyntaxErrorNamesLine) {
  try {
    ParseCellYaml("robot:\n  preset: [ur5\n", "", "c.yaml");
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_NE(e.status().message.find("c.yaml:"), std::string::npos) << e.what();
  }
}

TEST(CellFile, MeshesAreResolvedAndEmbedded) {
  const auto dir = std::filesystem::temp_directory_path() / "cellplan_cell_file_test";
  std::filesystem::create_directories(dir / "meshes");
  std::ofstream(dir / "meshes" / "tet.stl") << "solid t\n facet normal 0 0 1\n  outer loop\n"
                                              "   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n"
                                              "  endloop\n endfacet\nendsolid t\n";
  std::ofstream(dir / "cell.yaml") << "robot:\n  preset: ur5\nobstacles:\n  - name: scan\n"
                                      "    mesh: {path: meshes/tet.stl, scale: 0.001}\n";
  const CellFile f = LoadCellFile((dir / "cell.yaml").string());
  EXPECT_FALSE(f.cell.obstacles(0).shape().mesh().stl().empty());
  EXPECT_DOUBLE_EQ(f.cell.obstacles(0).shape().mesh().scale(), 0.001);

  std::ofstream(dir / "cell.yaml") << "robot:\n  preset: ur5\nobstacles:\n  - name: scan\n"
                                      "    mesh: {path: meshes/missing.stl}\n";
  try {
    LoadCellFile((dir / "cell.yaml").string());
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "obstacles[0].mesh.path");
    EXPECT_NE(e.status().message.find("cannot read"), std::string::npos) << e.what();
    EXPECT_NE(e.status().message.find(":5:"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(CellFile, UrdfRobotErrorsNameKeyAndElement) {
  const std::string robots = std::string(CELLPLAN_SOURCE_DIR) + "/deploy/robots";
  const std::string head = "robot:\n  urdf: " + robots + "/ur5.urdf\n  base_link: base_link\n";
  // Fine with every key.
  const CellFile ok = ParseCellYaml(head + "  tip_link: tool0\n  package_paths: {ur_description: " +
                                        robots + "/ur_description}\n  v_max: [1, 1, 1, 2, 2, 2]\n",
                                    "", "cell.yaml");
  EXPECT_DOUBLE_EQ(ok.robot.v_max(3), 2);  // the file overrides the URDF
  // No package path: the mesh's package is unknown, named with the link.
  try {
    ParseCellYaml(head + "  tip_link: tool0\n", "", "cell.yaml");
    ADD_FAILURE();
  } catch (const StatusError& e) {
    EXPECT_NE(e.status().message.find("cell.yaml:2:"), std::string::npos) << e.what();
    EXPECT_NE(e.status().message.find("unknown package 'ur_description'"), std::string::npos) << e.what();
    EXPECT_NE(e.status().message.find("link 'base_link_inertia'"), std::string::npos) << e.what();
  }
  ExpectError(head, "robot", 2, "'urdf' needs 'tip_link'");
  ExpectError("robot:\n  preset: ur5\n  tip_link: tool0\n", "robot.tip_link", 3, "needs 'urdf'");
  ExpectError(head + "  tip_link: tool0\n  preset: ur5\n", "robot.preset", 5, "cannot be combined");
}

TEST(CellFile, MissingFileIsAnError) {
  EXPECT_THROW(LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/tests/no-such-folder/cell.yaml"), StatusError);
}

TEST(CellContentHash, StableAndSensitive) {
  const CellFile a = ParseCellYaml(kMinimal, "", "a");
  const CellFile b = ParseCellYaml(kMinimal, "", "b");
  const std::string h = CellContentHash(a.robot, a.cell);
  EXPECT_EQ(h.size(), 16u);
  EXPECT_EQ(h.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(h, CellContentHash(b.robot, b.cell));
  CellFile c = a;
  c.cell.mutable_obstacles(0)->mutable_shape()->mutable_box()->set_x(1.61);
  EXPECT_NE(h, CellContentHash(c.robot, c.cell));
  c = a;
  c.robot.set_tcp_offset_z(0.16);
  EXPECT_NE(h, CellContentHash(c.robot, c.cell));
  // The cell's name changes no geometry; an obstacle's name is in collision reports: it counts.
  c = a;
  c.cell.set_name("renamed");
  EXPECT_EQ(h, CellContentHash(c.robot, c.cell));
  c.cell.clear_name();
  EXPECT_EQ(h, CellContentHash(c.robot, c.cell));
  c.cell.mutable_obstacles(0)->set_name("other");
  EXPECT_NE(h, CellContentHash(c.robot, c.cell));
}

TEST(SceneRef, CarriedOrNamedByHash) {
  const CellFile a = ParseCellYaml(kMinimal, "", "a");
  const std::string h = CellContentHash(a.robot, a.cell);
  SceneRef r = ResolveSceneRef(true, a.robot, true, a.cell, "");
  EXPECT_TRUE(r.carried);
  EXPECT_EQ(r.hash, h);
  r = ResolveSceneRef(true, a.robot, true, a.cell, h);
  EXPECT_TRUE(r.carried);
  r = ResolveSceneRef(false, {}, false, {}, h);
  EXPECT_FALSE(r.carried);
  EXPECT_EQ(r.hash, h);
  const std::vector<std::string> bad_hashes{"0000000000000000", "xyz", "../../etc/passwd", h + "0"};
  for (const std::string& bad : bad_hashes) {
    try {
      ResolveSceneRef(true, a.robot, true, a.cell, bad);
      ADD_FAILURE() << bad;
    } catch (const StatusError& e) {
      EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
      EXPECT_EQ(e.status().field, "scene_hash");
    }
  }
  EXPECT_THROW(ResolveSceneRef(false, {}, false, {}, "../x"), StatusError);
}

}  // namespace
}  // namespace cellplan::config
