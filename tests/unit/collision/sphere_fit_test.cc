// The fitted spheres cover every real UR5 link mesh (every vertex, and surface samples at 2 mm) and
// stay within their padding (15 mm by default); the inside test is robust to a hole in the mesh.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "common/collision/sphere_fit.h"
#include "tests/support/ur_robots.h"

namespace cellplan::collision {
namespace {

TriangleMesh UrMesh(const std::string& model, const std::string& link) {
  std::ifstream in(testing::RobotsDir() + "/ur_description/meshes/" + model + "/collision/" + link +
                       ".stl",
                   std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return LoadStlBytes(ss.str(), 1, link);
}

bool Covered(const SphereSet& s, const Eigen::Vector3d& p) {
  for (int k = 0; k < s.size(); ++k) {
    if ((p - Eigen::Vector3d(s.cx[k], s.cy[k], s.cz[k])).norm() <= s.r[k]) return true;
  }
  return false;
}

TEST(SphereFit, EveryUr5MeshPointIsInsideTheSpheres) {
  const SphereFitOptions options;
  for (const char* link : {"base", "shoulder", "upperarm", "forearm", "wrist1", "wrist2", "wrist3"}) {
    const TriangleMesh mesh = UrMesh("ur5", link);
    const SphereSet s = FitSpheres(mesh, options, link);
    ASSERT_GT(s.size(), 0) << link;
    int missed = 0;
    for (const Eigen::Vector3d& v : mesh.vertices) missed += Covered(s, v) ? 0 : 1;
    for (const Eigen::Vector3d& p : SampleSurface(mesh, 0.002)) missed += Covered(s, p) ? 0 : 1;
    EXPECT_EQ(missed, 0) << link;
  }
}

TEST(SphereFit, PaddingStaysWithinTheBound) {
  // A 0.1 m cube as a closed mesh: measured padding <= the requested padding.
  TriangleMesh cube;
  for (int i = 0; i < 8; ++i) cube.vertices.emplace_back(0.1 * (i & 1), 0.1 * ((i >> 1) & 1), 0.1 * (i >> 2));
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) cube.triangles.emplace_back(t[0], t[1], t[2]);
  SphereFitOptions options;
  options.padding = 0.01;
  const SphereSet s = FitSpheres(cube, options, "cube");
  for (const Eigen::Vector3d& p : SampleSurface(cube, 0.002)) EXPECT_TRUE(Covered(s, p));
  const double padding = MeasurePadding(s, cube);
  EXPECT_LE(padding, 0.01 + 1e-9);
  EXPECT_GT(padding, 0.001);  // the spheres do stick out: a real measurement, not zero
  EXPECT_TRUE(InsideMesh(cube, {0.05, 0.05, 0.05}));
  EXPECT_FALSE(InsideMesh(cube, {0.15, 0.05, 0.05}));
}

TEST(SphereFit, InsideTestSurvivesAHoleInTheMesh) {
  // A cube with one triangle missing (not watertight, like the UR10 forearm's mesh): even-odd ray
  // parity fails along rays through the hole; the winding number still says inside.
  TriangleMesh cube;
  for (int i = 0; i < 8; ++i) cube.vertices.emplace_back(0.1 * (i & 1), 0.1 * ((i >> 1) & 1), 0.1 * (i >> 2));
  const int f[11][3] = {{1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) cube.triangles.emplace_back(t[0], t[1], t[2]);
  for (const Eigen::Vector3d p : {Eigen::Vector3d(0.05, 0.05, 0.05), Eigen::Vector3d(0.02, 0.03, 0.01),
                                  Eigen::Vector3d(0.09, 0.08, 0.07)}) {
    EXPECT_TRUE(InsideMesh(cube, p)) << p.transpose();
  }
  EXPECT_FALSE(InsideMesh(cube, {0.05, 0.05, -0.05}));
  EXPECT_FALSE(InsideMesh(cube, {0.3, 0.05, 0.05}));
  // The fit still covers every surface point with few spheres: interior centres reach the corners
  // with 30 (15 mm padding); spheres of radius = padding on the surface (the fallback when the
  // inside test fails) would need over 100 for the 0.06 m^2 of surface.
  SphereFitOptions options;
  const SphereSet s = FitSpheres(cube, options, "cube");
  for (const Eigen::Vector3d& p : SampleSurface(cube, 0.002)) EXPECT_TRUE(Covered(s, p));
  EXPECT_LE(s.size(), 40);
}

}  // namespace
}  // namespace cellplan::collision
