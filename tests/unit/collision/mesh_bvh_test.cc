#include "common/collision/mesh_bvh.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>

#include "common/collision/collision_model.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/robot_model.h"

namespace cellplan::collision {
namespace {

using V = Eigen::Vector3d;

const V kA(0, 0, 0), kB(1, 0, 0), kC(0, 1, 0);  // unit right triangle in z = 0

TEST(SegmentTriangle, ExactCases) {
  // Parallel above the interior, 0.1 up.
  EXPECT_NEAR(SegmentTriangleDistanceSquared({0.1, 0.1, 0.1}, {0.3, 0.2, 0.1}, kA, kB, kC), 0.01,
              1e-15);
  // Crossing the interior.
  EXPECT_EQ(SegmentTriangleDistanceSquared({0.2, 0.2, -1}, {0.2, 0.2, 1}, kA, kB, kC), 0.0);
  // Touching the plane with one end inside.
  EXPECT_EQ(SegmentTriangleDistanceSquared({0.2, 0.2, 0}, {0.2, 0.2, 1}, kA, kB, kC), 0.0);
  // Vertical segment beside the hypotenuse, crossing z = 0 outside: distance to the edge.
  const double s = std::sqrt(0.5);
  EXPECT_NEAR(SegmentTriangleDistanceSquared({0.5 + 0.2 * s, 0.5 + 0.2 * s, -1},
                                             {0.5 + 0.2 * s, 0.5 + 0.2 * s, 1}, kA, kB, kC),
              0.04, 1e-12);
  // Skew segment passing over edge AB, below at x = 0.5: edge-edge distance 0.3.
  EXPECT_NEAR(SegmentTriangleDistanceSquared({0.5, -0.3, -1}, {0.5, -0.3, 1}, kA, kB, kC), 0.09,
              1e-12);
  // Beyond vertex B along +x: distance 0.5.
  EXPECT_NEAR(SegmentTriangleDistanceSquared({1.5, 0, 0}, {2, 0, 0}, kA, kB, kC), 0.25, 1e-15);
  // A point (degenerate segment) above the interior.
  EXPECT_NEAR(PointTriangleDistanceSquared({0.2, 0.3, -0.4}, kA, kB, kC), 0.16, 1e-15);
  // Coplanar segment crossing the triangle with both ends outside.
  EXPECT_NEAR(SegmentTriangleDistanceSquared({-1, 0.2, 0}, {2, 0.2, 0}, kA, kB, kC), 0.0, 1e-30);
  // Degenerate (collinear) triangle: distance to the segment it spans.
  EXPECT_NEAR(PointTriangleDistanceSquared({0.5, 0.3, 0}, kA, kB, {2, 0, 0}), 0.09, 1e-15);
}

// Distance by dense sampling of both the segment and the triangle: an upper bound that converges.
double SampledDistance(const V& p0, const V& p1, const V& a, const V& b, const V& c) {
  double best = INFINITY;
  const int n = 60;
  for (int i = 0; i <= n; ++i) {
    const V p = p0 + (p1 - p0) * (double(i) / n);
    for (int u = 0; u <= n; ++u) {
      for (int v = 0; u + v <= n; ++v) {
        const V x = a + (b - a) * (double(u) / n) + (c - a) * (double(v) / n);
        best = std::min(best, (p - x).norm());
      }
    }
  }
  return best;
}

TEST(SegmentTriangle, AgreesWithSampling) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  auto rv = [&] { return V(u(rng), u(rng), u(rng)); };
  for (int k = 0; k < 40; ++k) {
    const V a = rv(), b = rv(), c = rv(), p0 = rv(), p1 = rv();
    const double exact = std::sqrt(SegmentTriangleDistanceSquared(p0, p1, a, b, c));
    const double sampled = SampledDistance(p0, p1, a, b, c);
    // Exact <= any sampled pair; the sampling grid is within ~0.06 of every point.
    EXPECT_LE(exact, sampled + 1e-12) << k;
    EXPECT_GE(exact, sampled - 0.08) << k;
  }
}

TEST(BoxTriangle, ExactCases) {
  const V h(0.1, 0.2, 0.3);
  // Triangle in the plane z = 0.3 (touching the top face) and just above it.
  EXPECT_TRUE(BoxTriangleOverlap(h, {-1, -1, 0.3}, {1, -1, 0.3}, {0, 1, 0.3}));
  EXPECT_FALSE(BoxTriangleOverlap(h, {-1, -1, 0.3001}, {1, -1, 0.3001}, {0, 1, 0.3001}));
  // Big triangle slicing through the box.
  EXPECT_TRUE(BoxTriangleOverlap(h, {-5, -5, 0}, {5, -5, 0.1}, {0, 5, -0.1}));
  // An edge passing by a vertical box edge, the triangle leaning away from the box: only the
  // axis box-edge x triangle-edge, (1, 1, 0), separates it (box faces and the triangle normal do not).
  const V unit(1, 1, 1);
  for (const auto& [e, hit] : {std::pair{0.001, false}, std::pair{-0.001, true}}) {
    const V p(1 + e, 1 + e, 0), along(0.5, -0.5, 0), away(2, 2, 5);
    EXPECT_EQ(BoxTriangleOverlap(unit, p - along, p + along, p + away), hit) << e;
  }
  // Tiny triangle fully inside.
  EXPECT_TRUE(BoxTriangleOverlap(h, {0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}));
}

// A bumpy grid, as in collision_bench but smaller.
void Grid(int n, std::vector<V>* v, std::vector<Eigen::Vector3i>* t) {
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x = double(i) / (n - 1), y = double(j) / (n - 1);
      v->push_back({x, y, 0.05 * std::sin(9 * x) * std::cos(7 * y)});
    }
  }
  for (int i = 0; i + 1 < n; ++i) {
    for (int j = 0; j + 1 < n; ++j) {
      const int a = i * n + j, b = (i + 1) * n + j, c = (i + 1) * n + j + 1, d = i * n + j + 1;
      t->push_back({a, b, c});
      t->push_back({a, c, d});
    }
  }
}

TEST(MeshBvh, AgreesWithBruteForce) {
  std::vector<V> v;
  std::vector<Eigen::Vector3i> t;
  Grid(30, &v, &t);
  const MeshBvh bvh(v, t);
  EXPECT_EQ(bvh.triangle_count(), 2 * 29 * 29);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.2, 1.2), z(-0.15, 0.2), r(0.005, 0.08);
  int hits = 0, misses = 0;
  for (int k = 0; k < 400; ++k) {
    const V p0(u(rng), u(rng), z(rng));
    const V p1 = p0 + V(z(rng), z(rng), z(rng));
    const double radius = r(rng);
    bool brute = false;
    for (const auto& tri : t) {
      brute = brute || SegmentTriangleDistanceSquared(p0, p1, v[tri.x()], v[tri.y()], v[tri.z()]) <=
                           radius * radius;
    }
    EXPECT_EQ(bvh.CapsuleHits(p0, p1, radius), brute) << k;
    EXPECT_EQ(bvh.SphereHits(p0, radius),
              [&] {
                for (const auto& tri : t) {
                  if (PointTriangleDistanceSquared(p0, v[tri.x()], v[tri.y()], v[tri.z()]) <=
                      radius * radius) {
                    return true;
                  }
                }
                return false;
              }())
        << k;
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(u(rng) * 3, V(z(rng), z(rng), z(rng)).normalized()).toRotationMatrix();
    const V half(r(rng), r(rng), r(rng));
    bool brute_box = false;
    for (const auto& tri : t) {
      brute_box = brute_box || BoxTriangleOverlap(half, R.transpose() * (v[tri.x()] - p0),
                                                  R.transpose() * (v[tri.y()] - p0),
                                                  R.transpose() * (v[tri.z()] - p0));
    }
    EXPECT_EQ(bvh.BoxHits(R, p0, half), brute_box) << k;
    (brute ? hits : misses)++;
  }
  // Both outcomes are exercised.
  EXPECT_GT(hits, 40);
  EXPECT_GT(misses, 40);
}

// Two meshes within a distance: the tree pair traversal against every triangle pair, for a bumpy
// grid against a long thin prism (slivers, as on the sides of a link's cylinder), with and without
// the slivers split (max_edge): the same verdicts, both outcomes exercised.
TEST(MeshBvh, MeshWithinAgreesWithBruteForce) {
  std::vector<V> gv, pv;
  std::vector<Eigen::Vector3i> gt, pt;
  Grid(12, &gv, &gt);
  // A triangular prism 0.8 long, 0.03 across: 2 caps and 6 long side triangles.
  const double w = 0.03;
  for (double x : {0.0, 0.8}) {
    pv.push_back({x, 0, 0});
    pv.push_back({x, w, 0});
    pv.push_back({x, w / 2, w});
  }
  pt = {{0, 1, 2}, {3, 5, 4}, {0, 3, 4}, {0, 4, 1}, {1, 4, 5}, {1, 5, 2}, {2, 5, 3}, {2, 3, 0}};
  const auto tri_dist2 = [](const V& a, const V& b, const V& c, const V& d, const V& e, const V& f) {
    return std::min({SegmentTriangleDistanceSquared(a, b, d, e, f), SegmentTriangleDistanceSquared(b, c, d, e, f),
                     SegmentTriangleDistanceSquared(c, a, d, e, f), SegmentTriangleDistanceSquared(d, e, a, b, c),
                     SegmentTriangleDistanceSquared(e, f, a, b, c), SegmentTriangleDistanceSquared(f, d, a, b, c)});
  };
  const MeshBvh grid(gv, gt), prism(pv, pt), prism_split(pv, pt, 0.02);
  EXPECT_EQ(prism.triangle_count(), 8);
  EXPECT_GT(prism_split.triangle_count(), 8 * 20);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-0.3, 1.0), z(-0.1, 0.15), ang(-M_PI, M_PI), d(0.0, 0.05);
  int hits = 0, misses = 0;
  for (int k = 0; k < 300; ++k) {
    Eigen::Isometry3d grid_from_prism = Eigen::Isometry3d::Identity();
    grid_from_prism.linear() = Eigen::AngleAxisd(ang(rng), V(u(rng), u(rng), z(rng) + 0.2).normalized()).toRotationMatrix();
    grid_from_prism.translation() = V(u(rng), u(rng), z(rng));
    const double dist = d(rng);
    bool brute = false;
    for (const auto& a : gt) {
      for (const auto& b : pt) {
        brute = brute || tri_dist2(gv[a.x()], gv[a.y()], gv[a.z()], grid_from_prism * pv[b.x()],
                                   grid_from_prism * pv[b.y()], grid_from_prism * pv[b.z()]) <= dist * dist;
      }
    }
    EXPECT_EQ(grid.MeshWithin(prism, grid_from_prism, dist), brute) << k;
    EXPECT_EQ(grid.MeshWithin(prism_split, grid_from_prism, dist), brute) << k;
    EXPECT_EQ(prism_split.MeshWithin(grid, grid_from_prism.inverse(), dist), brute) << k;
    (brute ? hits : misses)++;
  }
  EXPECT_GT(hits, 30);
  EXPECT_GT(misses, 30);
}

TEST(MeshBvh, CapsuleMargin) {
  // Capsule of radius 0.05 lying 0.1 above a flat two-triangle floor.
  const std::vector<V> v = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  const std::vector<Eigen::Vector3i> t = {{0, 1, 2}, {0, 2, 3}};
  const MeshBvh bvh(v, t);
  const V p0(-0.3, 0.1, 0.1), p1(0.4, -0.2, 0.1);
  EXPECT_TRUE(bvh.CapsuleHits(p0, p1, 0.1));             // touching
  EXPECT_TRUE(bvh.CapsuleHits(p0, p1, 0.05 + 0.0501));   // within a 5 mm margin (+0.1 mm)
  EXPECT_FALSE(bvh.CapsuleHits(p0, p1, 0.05 + 0.0499));  // apart by more than the margin
  EXPECT_FALSE(MeshBvh({}, {}).CapsuleHits(p0, p1, 1.0));
}

// Through CollisionModel: a mesh plate facing the fingertips (boxes) and a held sphere, at exact
// distances from the TCP along the tool z axis.
TEST(CollisionModelMesh, GripperAndHeldSphereAgainstMeshUseMargin) {
  kinematics::RobotModel robot = kinematics::MakePresetRobot("ur5");
  robot.tcp_offset_z = 0.15;
  // Arm up, tool pointing sideways: nothing else near the plate.
  const kinematics::Joints q =
      (kinematics::Joints() << 0, -M_PI / 2, 0, -M_PI / 2, M_PI / 2, 0).finished();
  const Eigen::Isometry3d tcp = kinematics::ForwardKinematics(robot, q);
  const double margin = 0.005;
  auto check = [&](double d, const std::string& holding) {
    CellModel cell;
    cell.safety_margin = margin;
    cell.gripper.length = 0.15;
    cell.gripper.open_width = 0.08;
    cell.gripper.closed_width = 0.03;
    WorkpieceType ball;
    ball.name = "ball";
    ball.shape.kind = Shape::Kind::kSphere;
    ball.shape.radius = 0.02;
    cell.workpiece_types.push_back(ball);
    Obstacle plate;
    plate.name = "plate";
    plate.shape.kind = Shape::Kind::kMesh;
    plate.shape.mesh.vertices = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}};
    plate.shape.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    plate.pose = tcp * Eigen::Translation3d(0, 0, d);
    cell.obstacles.push_back(plate);
    return CollisionModel(robot, cell).Check(q, holding);
  };
  // Far away: free; touching, just within and just beyond the margin.
  EXPECT_FALSE(check(0.05, "").in_collision);
  CollisionResult r = check(0.0, "");
  EXPECT_TRUE(r.in_collision);
  EXPECT_EQ(r.body_a.rfind("gripper.finger_", 0), 0u) << r.body_a;
  EXPECT_EQ(r.body_b, "plate");
  EXPECT_TRUE(check(margin - 1e-4, "").in_collision);
  EXPECT_FALSE(check(margin + 1e-4, "").in_collision);
  EXPECT_TRUE(check(-0.01, "").in_collision);  // plate cuts through the fingers
  // Holding the ball (centre at the TCP): its surface is 0.02 beyond the TCP.
  r = check(0.02 + margin - 1e-4, "ball");
  EXPECT_TRUE(r.in_collision);
  EXPECT_EQ(r.body_a, "held:ball");
  EXPECT_EQ(r.body_b, "plate");
  EXPECT_FALSE(check(0.02 + margin + 1e-4, "ball").in_collision);
}

}  // namespace
}  // namespace cellplan::collision
