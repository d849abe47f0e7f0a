#pragma once
// The layer between a robot link's covering spheres and its exact mesh: the mesh's triangles split
// into a few parts, each wrapped by the convex hull of its triangles' vertices. Every triangle lies
// in its part's hull, so two links whose hulls are all farther apart than the margin have meshes
// farther apart than it too (the verdict "apart" is final); when some hulls are within the margin
// the caller confirms on the exact meshes. Hulls hug a link's housings and tube where two paddings
// of spheres overlap (the UR5's base / upper arm and forearm / wrist 2 pass within 20 mm).
//
// Fit: greedy bisection. The part whose best cut (planes across its principal and frame axes at 7
// quantiles of its triangle centroids, each triangle whole to one side, the 3 with the smallest boxes
// scored by hull volume) removes the most hull volume is cut, until `max_parts` or no cut removes 5 %.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace cellplan::collision {

class ConvexParts {
 public:
  struct Part {
    Eigen::Matrix3Xd vertices;  // the hull's vertices, in the mesh's frame
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // bounding sphere of the vertices
    double radius = 0;
    double volume = 0;            // of the hull (0 for a flat part)
    std::vector<int> triangles;   // the mesh triangles this part holds
  };

  // `triangles` index `vertices`; indices are assumed valid (the mesh loader checks them).
  ConvexParts(const std::vector<Eigen::Vector3d>& vertices,
              const std::vector<Eigen::Vector3i>& triangles, int max_parts);

  const std::vector<Part>& parts() const { return parts_; }

 private:
  std::vector<Part> parts_;
};

// True when every hull of `a` is farther than `margin` from every hull of `b` (b placed in a's frame
// by `a_from_b`): then the meshes are too. False: some pair of hulls may be within the margin.
bool ConvexPartsApart(const ConvexParts& a, const Eigen::Isometry3d& a_from_b, const ConvexParts& b,
                      double margin);
// The same against a box centred at the origin of its frame with half extents `half`, placed in
// a's frame by `a_from_box`, grown by `margin` along its axes (as the exact box-mesh check grows it).
bool ConvexPartsApartFromBox(const ConvexParts& a, const Eigen::Isometry3d& a_from_box,
                             const Eigen::Vector3d& half, double margin);

}  // namespace cellplan::collision
