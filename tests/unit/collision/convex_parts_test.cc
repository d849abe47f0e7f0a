// Convex parts of the robot link meshes (convex_parts.h): the hulls (Qhull) contain every vertex of
// their triangles, the GJK separation test agrees with brute-force polytope distances on both sides
// of the margin, and "hulls apart" is never said of two real UR5 link meshes the exact triangle
// distance finds within the margin.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>

#include "common/collision/cell_model.h"
#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/collision/convex_hull.h"
#include "common/collision/convex_parts.h"
#include "common/collision/gjk.h"
#include "common/collision/mesh_bvh.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "tests/support/ur_robots.h"

namespace cellplan::collision {
namespace {

using Eigen::Vector3d;

Eigen::Matrix3Xd Columns(const std::vector<Vector3d>& v) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = v[i];
  return m;
}

std::vector<Vector3d> UnitCube() {
  std::vector<Vector3d> c;
  for (int i = 0; i < 8; ++i) c.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  return c;
}

TEST(ConvexHull, KeepsTheExtremePointsAndMeasuresTheVolume) {
  std::vector<Vector3d> pts = UnitCube();
  pts.emplace_back(0.5, 0.5, 0.5);
  pts.emplace_back(0.2, 0.7, 0.1);
  pts.emplace_back(0.5, 0.5, 1.0);  // on a face: not a vertex
  const ConvexHull h = HullOf(pts);
  EXPECT_EQ(h.vertices.size(), 8u);
  EXPECT_NEAR(h.volume, 1.0, 1e-12);
  for (const Vector3d& p : pts) {
    for (const Eigen::Vector4d& pl : h.planes) EXPECT_LE(pl.head<3>().dot(p) + pl[3], 1e-12);
  }
}

TEST(ConvexHull, FlatInputKeepsEveryPoint) {
  const std::vector<Vector3d> flat = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.5, 0}};
  const ConvexHull h = HullOf(flat);
  EXPECT_EQ(h.vertices.size(), flat.size());
  EXPECT_EQ(h.volume, 0);
  EXPECT_TRUE(h.planes.empty());
  EXPECT_EQ(HullOf({{0, 0, 0}, {1, 0, 0}}).vertices.size(), 2u);
}

TEST(ConvexHullsApart, CubesOnBothSidesOfTheMargin) {
  const Eigen::Matrix3Xd cube = Columns(UnitCube());
  const double margin = 0.005;
  for (int k = 0; k < 50; ++k) {
    // A = R cube, B = R (cube + shift): the same distance as the cube and its shifted copy, whose
    // nearest features (faces, edges or corners, by `dir`) are `gap` apart.
    const Eigen::Matrix3d R = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    for (const Vector3d& dir : {Vector3d(1, 0, 0), Vector3d(1, 1, 0), Vector3d(1, 1, 1)}) {
      for (const double gap : {0.004, 0.006, 0.0, -0.01, 0.2}) {
        const Vector3d shift = dir + dir.normalized() * gap;
        Eigen::Isometry3d a_from_b = Eigen::Isometry3d::Identity();
        a_from_b.linear() = R;
        a_from_b.translation() = R * shift;
        const bool apart = ConvexHullsApart(R * cube, cube, a_from_b, margin, Vector3d::UnitX());
        EXPECT_EQ(apart, gap > margin) << "dir " << dir.transpose() << " gap " << gap;
      }
    }
  }
}

// Exact distance between two convex polytopes given as facet triangles (their surfaces; neither
// contains the other in the tests below): the least triangle-triangle distance.
double PolytopeDistance(const std::vector<std::array<Vector3d, 3>>& fa,
                        const std::vector<std::array<Vector3d, 3>>& fb) {
  double best = INFINITY;
  for (const auto& s : fa) {
    for (const auto& t : fb) {
      for (int e = 0; e < 3; ++e) {
        best = std::min(best, SegmentTriangleDistanceSquared(s[e], s[(e + 1) % 3], t[0], t[1], t[2]));
        best = std::min(best, SegmentTriangleDistanceSquared(t[e], t[(e + 1) % 3], s[0], s[1], s[2]));
      }
    }
  }
  return std::sqrt(best);
}

// The hull's facets as triangles (fan over the facet's vertices found on its plane).
std::vector<std::array<Vector3d, 3>> Facets(const ConvexHull& h) {
  std::vector<std::array<Vector3d, 3>> out;
  for (const Eigen::Vector4d& pl : h.planes) {
    std::vector<Vector3d> on;  // (Qt: facets are triangles; coplanar neighbours give the same polygon)
    for (const Vector3d& v : h.vertices) {
      if (std::abs(pl.head<3>().dot(v) + pl[3]) < 1e-9) on.push_back(v);
    }
    // Order around the centroid in the facet's plane.
    Vector3d c = Vector3d::Zero();
    for (const auto& v : on) c += v;
    c /= static_cast<double>(on.size());
    const Vector3d n = pl.head<3>();
    const Vector3d u = (on[0] - c).normalized(), w = n.cross(u);
    std::sort(on.begin(), on.end(), [&](const Vector3d& x, const Vector3d& y) {
      return std::atan2((x - c).dot(w), (x - c).dot(u)) < std::atan2((y - c).dot(w), (y - c).dot(u));
    });
    if (on.size() < 3) continue;
    for (size_t i = 1; i + 1 < on.size(); ++i) out.push_back({on[0], on[i], on[i + 1]});
  }
  return out;
}

TEST(ConvexHullsApart, AgreesWithBruteForceDistancesOfRandomPolytopes) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> g(0, 1);
  int apart = 0, near = 0;
  for (int k = 0; k < 40; ++k) {
    std::vector<Vector3d> pa, pb;
    for (int i = 0; i < 30; ++i) {
      pa.push_back(Vector3d(g(rng), g(rng), g(rng)).normalized() * 0.05 * (0.5 + 0.5 * std::min(std::abs(g(rng)), 1.0)));
      pb.push_back(Vector3d(g(rng), g(rng), g(rng)).normalized() * 0.04 * (0.5 + 0.5 * std::min(std::abs(g(rng)), 1.0)));
    }
    const ConvexHull ha = HullOf(pa), hb = HullOf(pb);
    // B rotated and placed so that the bounding spheres (0.1 + 0.08 radius sum) are apart.
    Eigen::Isometry3d a_from_b = Eigen::Isometry3d::Identity();
    a_from_b.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    a_from_b.translation() = Vector3d(g(rng), g(rng), g(rng)).normalized() * 0.19;
    std::vector<Vector3d> hb_in_a;
    for (const auto& v : hb.vertices) hb_in_a.push_back(a_from_b * v);
    ConvexHull hb_placed = hb;
    hb_placed.vertices = hb_in_a;
    for (auto& pl : hb_placed.planes) {
      const Vector3d n = a_from_b.linear() * pl.head<3>();
      pl = Eigen::Vector4d(n.x(), n.y(), n.z(), pl[3] - n.dot(a_from_b.translation()));
    }
    const double d = PolytopeDistance(Facets(ha), Facets(hb_placed));
    ASSERT_GT(d, 0);
    for (const double m : {d * 0.5, d - 1e-6, d + 1e-6, d * 1.5}) {
      const bool got = ConvexHullsApart(Columns(ha.vertices), Columns(hb.vertices), a_from_b, m,
                                        -a_from_b.translation());
      EXPECT_EQ(got, m < d) << "distance " << d << " margin " << m;
      (got ? apart : near) += 1;
    }
  }
  EXPECT_GT(apart, 40);
  EXPECT_GT(near, 40);
}

TEST(ConvexParts, EveryTriangleInOnePartAndEveryVertexInsideItsHull) {
  for (const char* model : {"ur5", "ur10"}) {
    const v1::RobotModel robot = testing::LoadUrRobot(model);
    const RobotGeometry geo = RobotGeometryFromProto(robot, "robot");
    ASSERT_EQ(geo.links.size(), 7u);
    for (const RobotLink& link : geo.links) {
      const TriangleMesh& mesh = link.shapes.at(0).shape.mesh;
      const auto t0 = std::chrono::steady_clock::now();
      const ConvexParts parts(mesh.vertices, mesh.triangles, 8);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      ASSERT_GE(parts.parts().size(), 1u);
      EXPECT_LE(parts.parts().size(), 8u);
      std::vector<int> owner(mesh.triangles.size(), 0);
      double volume = 0;
      size_t hull_vertices = 0;
      int flat_parts = 0;
      for (const ConvexParts::Part& p : parts.parts()) {
        volume += p.volume;
        hull_vertices += static_cast<size_t>(p.vertices.cols());
        // The hull of the part's vertices, recomputed here with its facets: every vertex of the
        // part's triangles lies inside it, and the part's vertices are mesh vertices.
        std::vector<Vector3d> own;
        for (Eigen::Index i = 0; i < p.vertices.cols(); ++i) {
          own.push_back(p.vertices.col(i));
          EXPECT_NE(std::find(mesh.vertices.begin(), mesh.vertices.end(), own.back()), mesh.vertices.end());
        }
        const ConvexHull h = HullOf(own);
        // A flat part keeps every vertex of its triangles (then each is one of the part's own).
        const bool flat = h.planes.empty();
        flat_parts += flat;
        for (int t : p.triangles) {
          ++owner.at(t);
          for (int k = 0; k < 3; ++k) {
            const Vector3d& v = mesh.vertices[mesh.triangles[t][k]];
            EXPECT_LE((v - p.centre).norm(), p.radius + 1e-12);
            if (flat) {
              EXPECT_NE(std::find(own.begin(), own.end(), v), own.end()) << link.name;
              continue;
            }
            double worst = -INFINITY;
            for (const Eigen::Vector4d& pl : h.planes) worst = std::max(worst, pl.head<3>().dot(v) + pl[3]);
            EXPECT_LE(worst, 1e-9) << model << " " << link.name << " triangle " << t;
          }
        }
      }
      for (size_t t = 0; t < owner.size(); ++t) EXPECT_EQ(owner[t], 1) << link.name << " triangle " << t;
      // No looser than one hull of the whole link.
      const ConvexHull whole = HullOf(mesh.vertices);
      EXPECT_LE(volume, whole.volume * (1 + 1e-9)) << link.name;
      std::printf("%s %-18s %zu parts (%d flat), %zu hull vertices, hull volume %.0f%% of one hull, fit %.1f ms\n",
                  model, link.name.c_str(), parts.parts().size(), flat_parts, hull_vertices, 100 * volume / whole.volume, ms);
    }
  }
}

// The real UR5's link pairs at random configurations: "hulls apart" only when the exact triangle
// distance of the two meshes exceeds the margin, and the hulls decide most of the pairs whose
// bounding boxes are near.
TEST(ConvexParts, NeverApartWhenTheUr5MeshesAreWithinTheMargin) {
  const v1::RobotModel msg = testing::LoadUrRobot("ur5");
  const kinematics::RobotModel robot = kinematics::RobotFromProto(msg, "robot");
  const RobotGeometry geo = RobotGeometryFromProto(msg, "robot");
  std::vector<ConvexParts> parts;
  std::vector<MeshBvh> bvh;
  for (const RobotLink& link : geo.links) {
    const TriangleMesh& mesh = link.shapes.at(0).shape.mesh;
    parts.emplace_back(mesh.vertices, mesh.triangles, 8);
    bvh.emplace_back(mesh.vertices, mesh.triangles);
  }
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  const double margin = 0.005;
  int within = 0, decided = 0, near_apart = 0;
  for (int k = 0; k < 300; ++k) {
    kinematics::Joints q;
    for (int j = 0; j < 6; ++j) q[j] = u(rng);
    const auto frames = kinematics::LinkFrames(robot, q);
    for (size_t i = 0; i < geo.links.size(); ++i) {
      for (size_t j = i + 2; j < geo.links.size(); ++j) {  // adjacent links touch by construction
        const Eigen::Isometry3d ti = frames[geo.links[i].frame] * geo.links[i].shapes[0].origin;
        const Eigen::Isometry3d tj = frames[geo.links[j].frame] * geo.links[j].shapes[0].origin;
        const Eigen::Isometry3d i_from_j = ti.inverse() * tj;
        const bool exact_within = bvh[i].MeshWithin(bvh[j], i_from_j, margin);
        const bool apart = ConvexPartsApart(parts[i], i_from_j, parts[j], margin);
        if (exact_within) {
          ++within;
          EXPECT_FALSE(apart) << geo.links[i].name << "/" << geo.links[j].name << " at " << q.transpose();
        } else if (bvh[i].MeshWithin(bvh[j], i_from_j, 0.03)) {
          ++near_apart;  // within 30 mm but apart by the margin: where the spheres cannot decide
          decided += apart;
        }
      }
    }
  }
  EXPECT_GT(within, 30);
  ASSERT_GT(near_apart, 100);
  EXPECT_GT(decided, near_apart / 2) << decided << " of " << near_apart;
  std::printf("meshes within the margin: %d pairs; within 30 mm but apart: %d, of which the hulls prove %d\n",
              within, near_apart, decided);
}

// Against a box, the margin grows the box along its axes (as MeshBvh::BoxHits does): a corner
// of the other hull sqrt(2) x 4 mm off a box edge is within that box, but apart by 6 mm along an axis.
TEST(ConvexParts, BoxGrownAlongItsAxesAsTheExactCheck) {
  const std::vector<Eigen::Vector3i> tri = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  const ConvexParts tip({{0, 0, 0}, {0.05, 0.05, 0.2}, {0.05, -0.05, 0.2}, {0.1, 0, 0.2}}, tri, 1);
  const Vector3d half(0.1, 0.1, 0.1);
  const double margin = 0.005;
  Eigen::Isometry3d tip_from_box = Eigen::Isometry3d::Identity();
  // The tip (origin of the tip's frame) 4 mm beyond the box's edge x = y = 0.1 diagonally.
  tip_from_box.translation() = -Vector3d(0.1 + 0.004 / std::sqrt(2.0), 0.1 + 0.004 / std::sqrt(2.0), 0);
  EXPECT_FALSE(ConvexPartsApartFromBox(tip, tip_from_box, half, margin));
  tip_from_box.translation() = -Vector3d(0.1 + 0.0045, 0.1 + 0.0045, 0);  // 6.4 mm, inside the grown box
  EXPECT_FALSE(ConvexPartsApartFromBox(tip, tip_from_box, half, margin));
  tip_from_box.translation() = -Vector3d(0.1 + 0.006, 0, 0);  // 6 mm off a face
  EXPECT_TRUE(ConvexPartsApartFromBox(tip, tip_from_box, half, margin));
}

}  // namespace
}  // namespace cellplan::collision
