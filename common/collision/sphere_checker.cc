#include "common/collision/sphere_checker.h"

#include <algorithm>
#include <cmath>

#include "common/collision/mesh_bvh.h"

namespace cellplan::collision {
namespace {

constexpr int kB = CoveringSpheres::kBlock;
using Points = Eigen::Matrix<double, 3, kB>;
using Row = Eigen::Array<double, 1, kB>;
constexpr double kNever = -1e30;  // radius of a padding entry: no distance is <= it

// Whether some sphere of `a`, placed by `t` and grown by `margin`, is within its radius of the shape
// whose distance function is `dist` (distance >= 0 from each column of a 3 x N matrix to the
// shape, as an array). The bounding sphere first, then block by block, stopping at the first hit.
template <class Dist>
bool AnyWithin(const CoveringSpheres& a, const Eigen::Isometry3d& t, double margin, const Dist& dist) {
  const Eigen::Matrix<double, 3, 1> bc = t * a.bound_centre();
  if (dist(bc)(0) > a.bound_radius() + margin) return false;
  const Eigen::Matrix3d rot = t.linear();
  const Eigen::Vector3d tr = t.translation();
  for (const CoveringSpheres::Block& b : a.blocks()) {
    const Points p = (rot * b.c).colwise() + tr;
    if ((dist(p) <= b.r + margin).any()) return true;
  }
  return false;
}

}  // namespace

CoveringSpheres::CoveringSpheres(const SphereSet& s) : set_(s) {
  const int n = s.size();
  // Bounding sphere: centre of the centres' box, radius reaching every sphere.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d c(s.cx[i], s.cy[i], s.cz[i]);
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  bound_c_ = n > 0 ? Eigen::Vector3d((lo + hi) / 2) : Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    bound_r_ = std::max(bound_r_, (Eigen::Vector3d(s.cx[i], s.cy[i], s.cz[i]) - bound_c_).norm() + s.r[i]);
  }
  // Blocks sorted by nothing in particular: the fit's greedy order puts the big spheres first,
  // which is the order most likely to hit early.
  for (int first = 0; first < n; first += kB) {
    Block b;
    b.c.setZero();
    b.r.setConstant(kNever);
    for (int k = 0; k < kB && first + k < n; ++k) {
      const int i = first + k;
      b.c.col(k) = Eigen::Vector3d(s.cx[i], s.cy[i], s.cz[i]);
      b.r(k) = s.r[i];
    }
    blocks_.push_back(b);
  }
}

bool SpheresTouchBox(const CoveringSpheres& a, const Eigen::Isometry3d& b_from_a,
                     const Eigen::Vector3d& half, double margin) {
  return AnyWithin(a, b_from_a, margin, [&half](const auto& p) {
    return (p.cwiseAbs().colwise() - half).cwiseMax(0.0).colwise().norm().array().eval();
  });
}

bool SpheresTouchSphere(const CoveringSpheres& a, const Eigen::Isometry3d& b_from_a, double radius,
                        double margin) {
  return AnyWithin(a, b_from_a, margin, [radius](const auto& p) {
    return (p.colwise().norm().array() - radius).cwiseMax(0.0).eval();
  });
}

bool SpheresTouchCapsule(const CoveringSpheres& a, const Eigen::Isometry3d& b_from_a,
                         double half_length, double radius, double margin) {
  return AnyWithin(a, b_from_a, margin, [half_length, radius](const auto& p) {
    const auto z = p.row(2).array();
    const auto dz = z - z.cwiseMax(-half_length).cwiseMin(half_length);
    const auto d = (p.row(0).array().square() + p.row(1).array().square() + dz.square()).sqrt();
    return (d - radius).cwiseMax(0.0).eval();
  });
}

bool SpheresTouchCylinder(const CoveringSpheres& a, const Eigen::Isometry3d& b_from_a,
                          double half_length, double radius, double margin) {
  return AnyWithin(a, b_from_a, margin, [half_length, radius](const auto& p) {
    const auto rho = (p.row(0).array().square() + p.row(1).array().square()).sqrt();
    const auto dr = (rho - radius).cwiseMax(0.0);
    const auto dz = (p.row(2).array().abs() - half_length).cwiseMax(0.0);
    return (dr.square() + dz.square()).sqrt().eval();
  });
}

bool SpheresTouchMesh(const CoveringSpheres& a, const Eigen::Isometry3d& b_from_a, const MeshBvh& b,
                      double margin) {
  if (!b.SphereHits(b_from_a * a.bound_centre(), a.bound_radius() + margin)) return false;
  const SphereSet& s = a.spheres();
  for (int i = 0; i < s.size(); ++i) {
    if (b.SphereHits(b_from_a * Eigen::Vector3d(s.cx[i], s.cy[i], s.cz[i]), s.r[i] + margin)) return true;
  }
  return false;
}

bool SpheresTouchSpheres(const CoveringSpheres& a, const Eigen::Isometry3d& b_from_a,
                         const CoveringSpheres& b, double margin) {
  // a's spheres against b's bounding sphere, then each survivor against b's blocks.
  const Eigen::Vector3d bc = b.bound_centre();
  const double br = b.bound_radius();
  if ((b_from_a * a.bound_centre() - bc).norm() > a.bound_radius() + br + margin) return false;
  const Eigen::Matrix3d rot = b_from_a.linear();
  const Eigen::Vector3d tr = b_from_a.translation();
  for (const CoveringSpheres::Block& blk : a.blocks()) {
    const Points p = (rot * blk.c).colwise() + tr;
    const Row near = (p.colwise() - bc).colwise().norm().array() - br;
    const auto candidates = near <= blk.r + margin;
    if (!candidates.any()) continue;
    for (int k = 0; k < kB; ++k) {
      if (!candidates(k)) continue;
      const Eigen::Vector3d c = p.col(k);
      const double reach = blk.r(k) + margin;
      for (const CoveringSpheres::Block& other : b.blocks()) {
        if (((other.c.colwise() - c).colwise().norm().array() <= other.r + reach).any()) return true;
      }
    }
  }
  return false;
}

}  // namespace cellplan::collision
