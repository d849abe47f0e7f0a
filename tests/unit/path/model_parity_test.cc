// IK and path check the same robot (issue 13 item 4): on 10,000 random configurations of robots
// with link meshes, the IK service's model and the path service's give the same verdict and name
// the same bodies.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "common/collision/cell_model.h"
#include "common/kinematics/robot_proto.h"
#include "services/ik/lib/model_cache.h"
#include "services/path/lib/path_service.h"
#include "tests/unit/path/demo_util.h"

namespace cellplan::path {
namespace {

// A box as a mesh, for link_meshes.
std::string BoxStl(double x, double y, double z) {
  collision::TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(x * ((i & 1) - 0.5), y * (((i >> 1) & 1) - 0.5), z * ((i >> 2) - 0.5));
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return collision::ToBinaryStl(m);
}

void ExpectParity(const v1::RobotModel& robot, const v1::CellModel& cell, int n) {
  ik::ModelCache cache;
  const auto ik_model = cache.Get(robot, cell);
  PathServiceOptions options;
  options.cache_dir = "";
  options.task_seeds = false;
  options.roadmap.num_nodes = 2;  // Locate's verdict is the collision check; the roadmap is a formality
  options.roadmap.k_neighbors = 1;
  options.roadmap.query_neighbors = 1;
  PathService path(options);
  ASSERT_TRUE(path.WaitUntilBuilt(robot, cell, "empty", std::chrono::seconds(60)));

  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  v1::LocateConfigsRequest req;
  *req.mutable_robot() = robot;
  *req.mutable_cell() = cell;
  std::vector<kinematics::Joints> qs(n);
  for (auto& q : qs) {
    for (int j = 0; j < 6; ++j) q[j] = u(rng);
    kinematics::JointsToProto(q, req.add_configs());
  }
  const v1::LocateConfigsResponse resp = path.LocateConfigs(req);
  ASSERT_EQ(resp.locations_size(), n);
  int colliding = 0, disagree = 0;
  for (int i = 0; i < n; ++i) {
    // Empty-handed path moves carry the fingers at the release width (issue #15).
    collision::CheckOptions released;
    released.released = true;
    const collision::CollisionResult r = ik_model->collision->Check(qs[i], released);
    const v1::ConfigLocation& loc = resp.locations(i);
    ASSERT_NE(loc.status(), v1::LOCATION_UNKNOWN);
    const bool path_collides = loc.status() == v1::LOCATION_INVALID;
    colliding += r.in_collision;
    if (path_collides != r.in_collision ||
        (r.in_collision && loc.reason() != "in collision: " + r.body_a + " touches " + r.body_b)) {
      if (++disagree <= 5) {
        ADD_FAILURE() << "config " << i << ": IK " << (r.in_collision ? r.body_a + "/" + r.body_b : "free")
                      << ", path " << loc.reason();
      }
    }
  }
  EXPECT_EQ(disagree, 0);
  // Both verdicts occur: the comparison means something.
  EXPECT_GT(colliding, n / 20);
  EXPECT_LT(colliding, n - n / 20);
}

TEST(ModelParity, UrdfRobotInTheDemoCell) {
  // The exact verdict (pinned spheres confirmed on the meshes); RealUr5DefaultChecker below runs
  // the default one (spheres, then convex parts).
  config::CellFile file =
      config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml");
  file.robot.set_collision_check(v1::COLLISION_CHECK_EXACT);
  ASSERT_GT(file.robot.links_size(), 0);
  ExpectParity(file.robot, file.cell, 10000);
}

// The default checker the demo plans with (spheres, convex parts, robot pairs confirmed on the
// meshes), and the second real robot in its cell (issue 12: nothing UR5-specific).
TEST(ModelParity, RealUr5DefaultChecker) {
  const config::CellFile file =
      config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml");
  ASSERT_EQ(file.robot.collision_check(), v1::COLLISION_CHECK_SPHERES);
  ExpectParity(file.robot, file.cell, 10000);
}

TEST(ModelParity, RealUr10InItsCell) {
  const config::CellFile file =
      config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/tests/data/cells/ur10_cell.yaml");
  ASSERT_GT(file.robot.links_size(), 0);
  ExpectParity(file.robot, file.cell, 10000);
}

TEST(ModelParity, PresetWithLinkMeshes) {
  config::CellFile file = testing::LoadDemoCell();
  v1::RobotModel robot;
  robot.set_preset("ur5");
  robot.set_tcp_offset_z(0.15);
  for (const auto& [link, size] : std::vector<std::pair<int, Eigen::Vector3d>>{
           {3, {0.12, 0.12, 0.12}}, {5, {0.1, 0.1, 0.1}}}) {
    auto* lm = robot.add_link_meshes();
    lm->set_link(link);
    lm->mutable_mesh()->set_stl(BoxStl(size.x(), size.y(), size.z()));
  }
  // The demo's allowed pairs name URDF links; this robot has the preset's bodies.
  file.cell.clear_allowed_collisions();
  auto* p = file.cell.add_allowed_collisions();
  p->set_a("base");
  p->set_b("table");
  ExpectParity(robot, file.cell, 10000);
}

}  // namespace
}  // namespace cellplan::path
