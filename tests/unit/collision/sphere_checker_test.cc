// The vectorised covering-sphere tests (blocks, padding entries, bounding sphere, early exit) give
// the same answer as a plain per-sphere reference, on random poses near each kind of body.
#include "common/collision/sphere_checker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "common/collision/mesh_bvh.h"

namespace cellplan::collision {
namespace {

// 1..40 spheres (not a multiple of the block size, so padding entries are exercised) in a 0.2 m box.
SphereSet RandomSet(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.1, 0.1), r(0.005, 0.04);
  SphereSet s;
  const int n = std::uniform_int_distribution<int>(1, 40)(rng);
  for (int i = 0; i < n; ++i) s.Add(u(rng), u(rng), u(rng), r(rng));
  return s;
}

Eigen::Isometry3d RandomPose(std::mt19937_64& rng, double reach) {
  std::uniform_real_distribution<double> u(-reach, reach);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  std::normal_distribution<double> g;
  t.linear() = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return t;
}

// The reference: any sphere whose distance from the body is <= its radius + margin.
template <class Dist>
bool Reference(const SphereSet& s, const Eigen::Isometry3d& t, double margin, const Dist& dist) {
  for (int i = 0; i < s.size(); ++i) {
    if (dist(t * Eigen::Vector3d(s.cx[i], s.cy[i], s.cz[i])) <= s.r[i] + margin) return true;
  }
  return false;
}

constexpr int kTrials = 4000;
constexpr double kMargin = 0.005;

TEST(SphereChecker, BoxSphereCapsuleCylinderAgreeWithThePerSphereReference) {
  std::mt19937_64 rng(7);
  const Eigen::Vector3d half(0.08, 0.05, 0.12);
  const double radius = 0.06, hl = 0.1;
  int hits[4] = {0, 0, 0, 0};
  for (int k = 0; k < kTrials; ++k) {
    const SphereSet set = RandomSet(rng);
    const CoveringSpheres cs(set);
    const Eigen::Isometry3d t = RandomPose(rng, 0.35);
    const bool box = SpheresTouchBox(cs, t, half, kMargin);
    EXPECT_EQ(box, Reference(set, t, kMargin, [&](const Eigen::Vector3d& p) {
                return (p - p.cwiseMax(-half).cwiseMin(half)).norm();
              }));
    const bool sph = SpheresTouchSphere(cs, t, radius, kMargin);
    EXPECT_EQ(sph, Reference(set, t, kMargin, [&](const Eigen::Vector3d& p) {
                return std::max(p.norm() - radius, 0.0);
              }));
    const bool cap = SpheresTouchCapsule(cs, t, hl, radius, kMargin);
    EXPECT_EQ(cap, Reference(set, t, kMargin, [&](const Eigen::Vector3d& p) {
                const double d2 = SegmentSegmentDistanceSquared(p, p, {0, 0, -hl}, {0, 0, hl});
                return std::max(std::sqrt(d2) - radius, 0.0);
              }));
    const bool cyl = SpheresTouchCylinder(cs, t, hl, radius, kMargin);
    EXPECT_EQ(cyl, Reference(set, t, kMargin, [&](const Eigen::Vector3d& p) {
                // Nearest point of the solid cylinder: clamp radially and along the axis.
                Eigen::Vector2d xy = p.head<2>();
                if (xy.norm() > radius) xy *= radius / xy.norm();
                const Eigen::Vector3d q(xy.x(), xy.y(), std::clamp(p.z(), -hl, hl));
                return (p - q).norm();
              }));
    hits[0] += box;
    hits[1] += sph;
    hits[2] += cap;
    hits[3] += cyl;
  }
  // Both answers occur for every kind: the comparison means something.
  for (int h : hits) {
    EXPECT_GT(h, kTrials / 20);
    EXPECT_LT(h, kTrials - kTrials / 10);
  }
}

TEST(SphereChecker, SpheresAgainstSpheresAndMeshAgreeWithTheReference) {
  std::mt19937_64 rng(11);
  // A mesh: a 0.2 m cube's 12 triangles.
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i) v.emplace_back(0.2 * (i & 1) - 0.1, 0.2 * ((i >> 1) & 1) - 0.1, 0.2 * (i >> 2) - 0.1);
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  std::vector<Eigen::Vector3i> tris;
  for (const auto& t : f) tris.emplace_back(t[0], t[1], t[2]);
  const MeshBvh bvh(v, tris);
  int hits_s = 0, hits_m = 0;
  for (int k = 0; k < kTrials; ++k) {
    const SphereSet a = RandomSet(rng), b = RandomSet(rng);
    const CoveringSpheres ca(a), cb(b);
    const Eigen::Isometry3d t = RandomPose(rng, 0.4);
    const bool ss = SpheresTouchSpheres(ca, t, cb, kMargin);
    bool ref = false;
    for (int i = 0; i < a.size() && !ref; ++i) {
      const Eigen::Vector3d c = t * Eigen::Vector3d(a.cx[i], a.cy[i], a.cz[i]);
      for (int j = 0; j < b.size() && !ref; ++j) {
        ref = (c - Eigen::Vector3d(b.cx[j], b.cy[j], b.cz[j])).norm() <= a.r[i] + b.r[j] + kMargin;
      }
    }
    EXPECT_EQ(ss, ref);
    hits_s += ss;
    // The surface of the cube (the BVH answers for triangles, not the solid): the per-sphere query.
    const bool sm = SpheresTouchMesh(ca, t, bvh, kMargin);
    bool ref_m = false;
    for (int i = 0; i < a.size() && !ref_m; ++i) {
      ref_m = bvh.SphereHits(t * Eigen::Vector3d(a.cx[i], a.cy[i], a.cz[i]), a.r[i] + kMargin);
    }
    EXPECT_EQ(sm, ref_m);
    hits_m += sm;
  }
  EXPECT_GT(hits_s, kTrials / 20);
  EXPECT_LT(hits_s, kTrials - kTrials / 10);
  EXPECT_GT(hits_m, kTrials / 10);
  EXPECT_LT(hits_m, kTrials - kTrials / 10);
}

TEST(SphereChecker, BoundingSphereContainsEverySphere) {
  std::mt19937_64 rng(3);
  for (int k = 0; k < 200; ++k) {
    const SphereSet s = RandomSet(rng);
    const CoveringSpheres cs(s);
    for (int i = 0; i < s.size(); ++i) {
      EXPECT_LE((Eigen::Vector3d(s.cx[i], s.cy[i], s.cz[i]) - cs.bound_centre()).norm() + s.r[i],
                cs.bound_radius() + 1e-12);
    }
  }
}

}  // namespace
}  // namespace cellplan::collision
