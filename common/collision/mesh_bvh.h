#pragma once
// Exact primitive-vs-triangle tests and a static AABB tree over a triangle mesh, for the hot path
// "robot body vs large STL obstacle" (FCL's OBB traversal and GJK per triangle cost ~50 us there).
// All queries are inclusive: touching counts as a hit, so callers stay conservative.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace cellplan::collision {

// Squared distance between point p and triangle (a, b, c). Degenerate triangles are handled.
double PointTriangleDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c);
// Squared distance between segments p0-p1 and q0-q1 (either may be a point).
double SegmentSegmentDistanceSquared(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                     const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);
// Squared distance between segment p0-p1 and triangle (a, b, c); 0 when they intersect.
double SegmentTriangleDistanceSquared(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                      const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                      const Eigen::Vector3d& c);
// True when the box centred at the origin with half extents `half` (axis-aligned in its own frame)
// and the triangle (a, b, c), given in that frame, intersect or touch (separating-axis test).
bool BoxTriangleOverlap(const Eigen::Vector3d& half, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// Axis-aligned bounding-volume tree over a triangle mesh, in the mesh's own frame. Built once.
class MeshBvh {
 public:
  // `max_edge` > 0: triangles with a longer edge are bisected (across that edge) until none is
  // longer, so that the boxes of long slivers (the sides of a cylinder) stay tight. The surface is
  // the same; only the tree's pieces are smaller.
  MeshBvh(const std::vector<Eigen::Vector3d>& vertices,
          const std::vector<Eigen::Vector3i>& triangles, double max_edge = 0);

  // Capsule: segment p0-p1 (mesh frame) swept by `radius`: any triangle within `radius`?
  bool CapsuleHits(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double radius) const;
  // Sphere of `radius` centred at c (mesh frame).
  bool SphereHits(const Eigen::Vector3d& c, double radius) const {
    return CapsuleHits(c, c, radius);
  }
  // Box with half extents `half`, pose box->mesh given by rotation R and centre t.
  bool BoxHits(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
               const Eigen::Vector3d& half) const;

  // Another mesh's tree, placed in this mesh's frame by `this_from_other`: is any triangle of it
  // within `distance` of a triangle of this one (touching and intersecting count)? Exact
  // triangle-triangle distances below pairs of boxes closer than `distance`; stops at the first hit.
  bool MeshWithin(const MeshBvh& other, const Eigen::Isometry3d& this_from_other, double distance) const;

  int triangle_count() const { return static_cast<int>(tris_.size()); }

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    int left = -1;  // children (-1: leaf)
    int right = -1;
    int first = 0, count = 0;  // leaf: triangles [first, first + count) of tris_
  };
  struct Tri {
    Eigen::Vector3d a, b, c;
  };
  int Build(int first, int count);
  template <class LeafTest>
  bool Query(const Eigen::Vector3d& qlo, const Eigen::Vector3d& qhi, const LeafTest& leaf) const;

  std::vector<Tri> tris_;
  std::vector<Node> nodes_;
};

}  // namespace cellplan::collision
