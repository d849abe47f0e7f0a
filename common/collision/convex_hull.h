#pragma once
// The convex hull of a point set (Qhull), as what a support-function query needs: the hull's
// vertices (a subset of the input points) and, for fitting, its volume.
#include <Eigen/Core>
#include <vector>

namespace cellplan::collision {

struct ConvexHull {
  std::vector<Eigen::Vector3d> vertices;  // the extreme points of the input
  double volume = 0;
  // The facets' planes (n, offset), outward unit n: a point x is inside when n.x + offset <= 0.
  // Empty for a flat input. For tests proving that the input lies in the hull.
  std::vector<Eigen::Vector4d> planes;
};

// Flat, collinear or fewer than 4 points (no 3-d hull): every input point is kept and the volume is
// 0 (no planes), so the support of `vertices` in any direction is still the input's. Deterministic.
ConvexHull HullOf(const std::vector<Eigen::Vector3d>& points);

}  // namespace cellplan::collision
