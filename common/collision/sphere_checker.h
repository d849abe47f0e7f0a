#pragma once
// The covering-sphere checks of the hot path: does any sphere of a body (sphere_set.h), grown by
// the margin, touch another body? The spheres contain the body's mesh, so "no" is final for the mesh
// too; "yes" is the spheres' verdict (conservative), which the exact mode confirms on the mesh.
//
// Layout: blocks of kBlock spheres (structure of arrays, padded with spheres that never touch) so
// each test is one Eigen expression over a block; a bounding sphere of the whole set is tested
// first, and the scan stops at the first touching block.
#include <Eigen/Geometry>
#include <vector>

#include "common/collision/sphere_set.h"

namespace cellplan::collision {

class MeshBvh;

class CoveringSpheres {
 public:
  static constexpr int kBlock = 8;
  struct Block {
    Eigen::Matrix<double, 3, kBlock> c;  // centres, one column per sphere
    Eigen::Array<double, 1, kBlock> r;   // radii; padding entries are -1e30 (never touch)
  };

  // `spheres` must be non-empty with finite centres and radii > 0 (RobotGeometryFromProto checks).
  explicit CoveringSpheres(const SphereSet& spheres);

  const SphereSet& spheres() const { return set_; }
  const std::vector<Block>& blocks() const { return blocks_; }
  const Eigen::Vector3d& bound_centre() const { return bound_c_; }
  double bound_radius() const { return bound_r_; }

 private:
  SphereSet set_;
  std::vector<Block> blocks_;
  Eigen::Vector3d bound_c_ = Eigen::Vector3d::Zero();
  double bound_r_ = 0;
};

// `b_from_a` maps a's frame to b's frame. The other body is given in its own frame: a box centred
// at the origin with half extents `half`; a sphere at the origin; a capsule (segment
// z in [-half_length, half_length], swept by `radius`); a solid cylinder (axis z, height
// 2 * half_length); a triangle mesh's BVH; another covering.
bool SpheresTouchBox(const CoveringSpheres& a, const Eigen::Isometry3d& b_from_a,
                     const Eigen::Vector3d& half, double margin);
bool SpheresTouchSphere(const CoveringSpheres& a, const Eigen::Isometry3d& b_from_a, double radius,
                        double margin);
bool SpheresTouchCapsule(const CoveringSpheres& a, const Eigen::Isometry3d& b_from_a,
                         double half_length, double radius, double margin);
bool SpheresTouchCylinder(const CoveringSpheres& a, const Eigen::Isometry3d& b_from_a,
                          double half_length, double radius, double margin);
bool SpheresTouchMesh(const CoveringSpheres& a, const Eigen::Isometry3d& b_from_a, const MeshBvh& b,
                      double margin);
bool SpheresTouchSpheres(const CoveringSpheres& a, const Eigen::Isometry3d& b_from_a,
                         const CoveringSpheres& b, double margin);

}  // namespace cellplan::collision
