#pragma once
// Are two convex polytopes (each the convex hull of its vertices) farther apart than a margin?
// GJK on the Minkowski difference, used only as a search for a separating direction: the verdict
// "apart" is proven by the direction found (every vertex of A and of B projected on it, the gap
// between the two projections above the margin), so it holds whatever the simplex arithmetic did.
// "Not apart" is conservative (the hulls may be within the margin, or the search gave up).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cellplan::collision {

// `a`: 3 x n vertices in A's frame; `b`: 3 x m vertices in B's frame, placed in A's frame by
// `a_from_b`; `guess`: a first direction from B towards A (e.g. between their centres; any value).
bool ConvexHullsApart(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b,
                      const Eigen::Isometry3d& a_from_b, double margin, const Eigen::Vector3d& guess);

}  // namespace cellplan::collision
