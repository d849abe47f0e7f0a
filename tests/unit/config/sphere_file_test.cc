// The pinned covering spheres: the demo cell carries them on the wire, a stale file names the link,
// and the cell keys robot.spheres / robot.collision_check are checked.
#include "common/config/sphere_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/config/cell_file.h"
#include "common/status/status.h"

namespace cellplan::config {
namespace {

const std::string kRobots = std::string(CELLPLAN_SOURCE_DIR) + "/deploy/robots";

std::string UrdfHead() {
  return "robot:\n  urdf: " + kRobots + "/ur5.urdf\n  base_link: base_link\n  tip_link: tool0\n"
         "  package_paths: {ur_description: " + kRobots + "/ur_description}\n";
}

TEST(SphereFile, TheRealUr5CellCarriesPinnedSpheresForEveryLink) {
  const CellFile f = LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml");
  ASSERT_EQ(f.robot.links_size(), 7);
  for (const auto& link : f.robot.links()) {
    ASSERT_EQ(link.collision_size(), 1) << link.name();
    EXPECT_GT(link.collision(0).spheres_size(), 0) << link.name();
    for (const auto& s : link.collision(0).spheres()) EXPECT_GT(s.radius(), 0) << link.name();
  }
  EXPECT_EQ(f.robot.collision_check(), v1::COLLISION_CHECK_SPHERES);
}

TEST(SphereFile, WriteThenApplyRoundTripsExactly) {
  v1::RobotModel robot;
  auto* link = robot.add_links();
  link->set_name("l");
  link->add_collision()->mutable_shape()->mutable_mesh()->set_stl("not really an stl");
  SphereFile file;
  file.header = "test\nsecond line";
  file.padding_bound = 0.015;
  SphereFileEntry e;
  e.link = "l";
  e.mesh_hash = MeshContentHash(link->collision(0).shape().mesh());
  e.spheres.Add(0.1, -0.2, 1.0 / 3.0, 0.0123456789012345);
  e.spheres.Add(0, 0, 0, 0.02);
  file.entries.push_back(e);
  const std::string path = (std::filesystem::temp_directory_path() / "cellplan_sphere_file_test.yaml").string();
  ASSERT_TRUE(WriteSphereFile(file, path));
  ApplySphereFile(path, "robot.spheres", &robot);
  ASSERT_EQ(robot.links(0).collision(0).spheres_size(), 2);
  EXPECT_EQ(robot.links(0).collision(0).spheres(0).z(), 1.0 / 3.0);  // bit-exact
  EXPECT_EQ(robot.links(0).collision(0).spheres(0).radius(), 0.0123456789012345);
  // Another mesh: the entry is stale, and the error names the link.
  robot.mutable_links(0)->mutable_collision(0)->mutable_shape()->mutable_mesh()->set_stl("changed");
  try {
    ApplySphereFile(path, "robot.spheres", &robot);
    ADD_FAILURE() << "a stale sphere file was accepted";
  } catch (const StatusError& ex) {
    EXPECT_EQ(ex.status().field, "robot.spheres");
    EXPECT_NE(ex.status().message.find("stale spheres for link 'l'"), std::string::npos) << ex.what();
  }
  // An unknown link.
  robot.mutable_links(0)->set_name("other");
  EXPECT_THROW(ApplySphereFile(path, "robot.spheres", &robot), StatusError);
  std::filesystem::remove(path);
}

TEST(SphereFile, StaleUr5FileInACellIsAnErrorNamingTheLink) {
  // The UR5's spheres pinned to the UR10: every mesh differs; the first entry's link is named.
  const std::string yaml = "robot:\n  urdf: " + kRobots + "/ur10.urdf\n  base_link: base_link\n  tip_link: tool0\n"
                           "  package_paths: {ur_description: " + kRobots + "/ur_description}\n"
                           "  spheres: " + kRobots + "/ur5_spheres.yaml\n";
  try {
    ParseCellYaml(yaml, "", "cell.yaml");
    ADD_FAILURE() << "stale spheres accepted";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "robot.spheres");
    EXPECT_NE(e.status().message.find("cell.yaml:6:"), std::string::npos) << e.what();
    EXPECT_NE(e.status().message.find("stale spheres for link 'base_link_inertia'"), std::string::npos) << e.what();
  }
}

TEST(SphereFile, CollisionCheckKey) {
  EXPECT_EQ(ParseCellYaml(UrdfHead() + "  collision_check: exact\n", "", "c").robot.collision_check(),
            v1::COLLISION_CHECK_EXACT);
  try {
    ParseCellYaml(UrdfHead() + "  collision_check: fast\n", "", "cell.yaml");
    ADD_FAILURE();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "robot.collision_check");
    EXPECT_NE(e.status().message.find("expected 'spheres' or 'exact'"), std::string::npos) << e.what();
  }
  try {
    ParseCellYaml("robot:\n  preset: ur5\n  spheres: x.yaml\n", "", "cell.yaml");
    ADD_FAILURE();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "robot.spheres");
  }
}

}  // namespace
}  // namespace cellplan::config
