#pragma once
// Closest points on a segment and on a triangle (Ericson, Real-Time Collision Detection 5.1.2 and
// 5.1.5), with the barycentric weights of the answer: the exact triangle distances of MeshBvh and
// the simplex steps of the convex hulls' GJK (gjk.cc) share them. Inline: both are hot paths.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace cellplan::collision {

// The point of segment [a, b] closest to p; w (optional, 2): its weights on a and b.
inline Eigen::Vector3d ClosestOnSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                        const Eigen::Vector3d& b, double* w = nullptr) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  if (w) w[0] = 1 - t, w[1] = t;
  return a + t * ab;
}

// The point of triangle (a, b, c) closest to p; a degenerate (collinear) triangle gives the
// closest point of its edges. w (optional, 3): its weights on a, b and c.
inline Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                         const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                         double* w = nullptr) {
  const auto set = [w](double wa, double wb, double wc) {
    if (w) w[0] = wa, w[1] = wb, w[2] = wc;
  };
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return set(1, 0, 0), a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return set(0, 1, 0), b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0 && d1 - d3 > 0) {
    const double v = d1 / (d1 - d3);
    return set(1 - v, v, 0), Eigen::Vector3d(a + v * ab);
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return set(0, 0, 1), c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0 && d2 - d6 > 0) {
    const double t = d2 / (d2 - d6);
    return set(1 - t, 0, t), Eigen::Vector3d(a + t * ac);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0 && (d4 - d3) + (d5 - d6) > 0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return set(0, 1 - t, t), Eigen::Vector3d(b + t * (c - b));
  }
  const double sum = va + vb + vc;
  if (sum > 0 && va >= 0 && vb >= 0 && vc >= 0) {
    set(va / sum, vb / sum, vc / sum);
    return (va * a + vb * b + vc * c) / sum;
  }
  // Degenerate: the nearest of the three edges.
  const Eigen::Vector3d* v[3] = {&a, &b, &c};
  double best = INFINITY;
  Eigen::Vector3d out = a;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    double s[2];
    const Eigen::Vector3d x = ClosestOnSegment(p, *v[i], *v[j], s);
    if ((p - x).squaredNorm() < best) {
      best = (p - x).squaredNorm();
      out = x;
      if (w) {
        w[0] = w[1] = w[2] = 0;
        w[i] = s[0];
        w[j] = s[1];
      }
    }
  }
  return out;
}

}  // namespace cellplan::collision
