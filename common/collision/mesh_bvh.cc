#include "common/collision/mesh_bvh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "common/collision/closest_point.h"

namespace cellplan::collision {
namespace {
using V = Eigen::Vector3d;
}  // namespace

double SegmentSegmentDistanceSquared(const V& p0, const V& p1, const V& q0, const V& q1) {
  // Ericson 5.1.9, with clamping for degenerate segments.
  const V d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kEps = 1e-30;
  double s = 0, t = 0;
  if (a <= kEps && e <= kEps) return r.squaredNorm();
  if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), den = a * e - b * b;
      s = den > 0 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + d1 * s) - (q0 + d2 * t)).squaredNorm();
}

double PointTriangleDistanceSquared(const V& p, const V& a, const V& b, const V& c) {
  const V n = (b - a).cross(c - a);
  if (n.squaredNorm() <= 1e-300) {
    // Degenerate triangle: distance to its edges.
    return std::min({SegmentSegmentDistanceSquared(p, p, a, b),
                     SegmentSegmentDistanceSquared(p, p, b, c),
                     SegmentSegmentDistanceSquared(p, p, c, a)});
  }
  return (p - ClosestOnTriangle(p, a, b, c)).squaredNorm();
}

double SegmentTriangleDistanceSquared(const V& p0, const V& p1, const V& a, const V& b,
                                      const V& c) {
  // If the segment crosses the triangle the distance is 0; otherwise the closest pair has a point
  // on a segment end or on a triangle edge.
  const V n = (b - a).cross(c - a);
  const double s0 = n.dot(p0 - a), s1 = n.dot(p1 - a);
  if (((s0 <= 0 && s1 >= 0) || (s0 >= 0 && s1 <= 0)) && s0 != s1) {
    const V x = p0 + (p1 - p0) * (s0 / (s0 - s1));
    // Inside test by the signs of the sub-triangle normals (inclusive).
    if (n.dot((b - a).cross(x - a)) >= 0 && n.dot((c - b).cross(x - b)) >= 0 &&
        n.dot((a - c).cross(x - c)) >= 0) {
      return 0;
    }
  }
  double d = std::min(PointTriangleDistanceSquared(p0, a, b, c),
                      PointTriangleDistanceSquared(p1, a, b, c));
  d = std::min(d, SegmentSegmentDistanceSquared(p0, p1, a, b));
  d = std::min(d, SegmentSegmentDistanceSquared(p0, p1, b, c));
  d = std::min(d, SegmentSegmentDistanceSquared(p0, p1, c, a));
  return d;
}

bool BoxTriangleOverlap(const V& h, const V& a, const V& b, const V& c) {
  // Akenine-Moller's separating axes: box faces, triangle normal, 9 edge cross products.
  // Separated only when strictly apart on some axis (touching overlaps).
  const auto separated = [&](const V& axis) {
    const double pa = axis.dot(a), pb = axis.dot(b), pc = axis.dot(c);
    const double r = h.x() * std::abs(axis.x()) + h.y() * std::abs(axis.y()) +
                     h.z() * std::abs(axis.z());
    return std::min({pa, pb, pc}) > r || std::max({pa, pb, pc}) < -r;
  };
  for (int k = 0; k < 3; ++k) {
    if (std::min({a[k], b[k], c[k]}) > h[k] || std::max({a[k], b[k], c[k]}) < -h[k]) return false;
  }
  const V e[3] = {b - a, c - b, a - c};
  if (separated(e[0].cross(e[1]))) return false;
  for (const V& edge : e) {
    for (int k = 0; k < 3; ++k) {
      if (separated(V::Unit(k).cross(edge))) return false;
    }
  }
  return true;
}

MeshBvh::MeshBvh(const std::vector<V>& vertices, const std::vector<Eigen::Vector3i>& triangles,
                 double max_edge) {
  tris_.reserve(triangles.size());
  const double max2 = max_edge * max_edge;
  std::vector<Tri> todo;
  for (const auto& t : triangles) {
    todo.push_back({vertices[t.x()], vertices[t.y()], vertices[t.z()]});
    while (!todo.empty()) {
      const Tri x = todo.back();
      todo.pop_back();
      const double ab = (x.b - x.a).squaredNorm(), bc = (x.c - x.b).squaredNorm(), ca = (x.a - x.c).squaredNorm();
      if (max_edge <= 0 || std::max({ab, bc, ca}) <= max2) {
        tris_.push_back(x);
      } else if (ab >= bc && ab >= ca) {  // bisect the longest edge
        const V m = (x.a + x.b) / 2;
        todo.push_back({x.a, m, x.c});
        todo.push_back({m, x.b, x.c});
      } else if (bc >= ca) {
        const V m = (x.b + x.c) / 2;
        todo.push_back({x.a, x.b, m});
        todo.push_back({x.a, m, x.c});
      } else {
        const V m = (x.c + x.a) / 2;
        todo.push_back({x.a, x.b, m});
        todo.push_back({m, x.b, x.c});
      }
    }
  }
  nodes_.reserve(2 * tris_.size() + 1);
  if (!tris_.empty()) Build(0, static_cast<int>(tris_.size()));
}

int MeshBvh::Build(int first, int count) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  V lo = V::Constant(INFINITY), hi = -lo;
  for (int i = first; i < first + count; ++i) {
    const Tri& t = tris_[i];
    lo = lo.cwiseMin(t.a).cwiseMin(t.b).cwiseMin(t.c);
    hi = hi.cwiseMax(t.a).cwiseMax(t.b).cwiseMax(t.c);
  }
  nodes_[id].lo = lo;
  nodes_[id].hi = hi;
  constexpr int kLeafSize = 4;
  if (count <= kLeafSize) {
    nodes_[id].first = first;
    nodes_[id].count = count;
    return id;
  }
  // Median split of the centroids along the longest axis.
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const int mid = first + count / 2;
  std::nth_element(tris_.begin() + first, tris_.begin() + mid, tris_.begin() + first + count,
                   [axis](const Tri& x, const Tri& y) {
                     return x.a[axis] + x.b[axis] + x.c[axis] < y.a[axis] + y.b[axis] + y.c[axis];
                   });
  const int left = Build(first, mid - first);
  const int right = Build(mid, first + count - mid);
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

template <class LeafTest>
bool MeshBvh::Query(const V& qlo, const V& qhi, const LeafTest& leaf) const {
  if (nodes_.empty()) return false;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if ((n.lo.array() > qhi.array()).any() || (n.hi.array() < qlo.array()).any()) continue;
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        if (leaf(tris_[i])) return true;
      }
      continue;
    }
    // Depth is ~log2(n / 4) for a median split; 128 covers any mesh that fits in memory.
    stack[top++] = n.right;
    stack[top++] = n.left;
  }
  return false;
}

bool MeshBvh::CapsuleHits(const V& p0, const V& p1, double radius) const {
  const V lo = p0.cwiseMin(p1).array() - radius, hi = p0.cwiseMax(p1).array() + radius;
  const double r2 = radius * radius;
  return Query(lo, hi, [&](const Tri& t) {
    return SegmentTriangleDistanceSquared(p0, p1, t.a, t.b, t.c) <= r2;
  });
}

bool MeshBvh::BoxHits(const Eigen::Matrix3d& R, const V& t, const V& half) const {
  const V ext = R.cwiseAbs() * half;
  const Eigen::Matrix3d Rt = R.transpose();
  return Query(t - ext, t + ext, [&](const Tri& tri) {
    return BoxTriangleOverlap(half, Rt * (tri.a - t), Rt * (tri.b - t), Rt * (tri.c - t));
  });
}

bool MeshBvh::MeshWithin(const MeshBvh& other, const Eigen::Isometry3d& this_from_other,
                         double distance) const {
  if (nodes_.empty() || other.nodes_.empty()) return false;
  const Eigen::Matrix3d R = this_from_other.linear();
  const Eigen::Matrix3d absR = R.cwiseAbs();
  const V t = this_from_other.translation();
  const double d2 = distance * distance;
  // Two triangles are within d when an edge of one is within d of the other (an intersection
  // crosses some edge; otherwise the closest points lie on an edge of one of them).
  const auto tri_within = [d2](const Tri& x, const V& a, const V& b, const V& c) {
    return SegmentTriangleDistanceSquared(x.a, x.b, a, b, c) <= d2 ||
           SegmentTriangleDistanceSquared(x.b, x.c, a, b, c) <= d2 ||
           SegmentTriangleDistanceSquared(x.c, x.a, a, b, c) <= d2 ||
           SegmentTriangleDistanceSquared(a, b, x.a, x.b, x.c) <= d2 ||
           SegmentTriangleDistanceSquared(b, c, x.a, x.b, x.c) <= d2 ||
           SegmentTriangleDistanceSquared(c, a, x.a, x.b, x.c) <= d2;
  };
  std::vector<std::pair<int, int>> stack;
  stack.reserve(64);
  stack.emplace_back(0, 0);
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    const Node& n = nodes_[i];
    const Node& m = other.nodes_[j];
    // m's box in this frame (its axis-aligned hull): apart by more than d on one axis = apart.
    const V mc = R * ((m.lo + m.hi) / 2) + t;
    const V mh = absR * ((m.hi - m.lo) / 2);
    const V nc = (n.lo + n.hi) / 2, nh = (n.hi - n.lo) / 2;
    if (((mc - nc).cwiseAbs() - nh - mh).maxCoeff() > distance) continue;
    // The boxes' bounding spheres (rotation does not inflate them): prunes diagonal neighbours.
    if ((mc - nc).norm() > (m.hi - m.lo).norm() / 2 + nh.norm() + distance) continue;
    const bool n_leaf = n.left < 0, m_leaf = m.left < 0;
    if (n_leaf && m_leaf) {
      for (int q = m.first; q < m.first + m.count; ++q) {
        const Tri& o = other.tris_[q];
        const V a = R * o.a + t, b = R * o.b + t, c = R * o.c + t;
        const V oc = (a + b + c) / 3;
        const double orad = std::sqrt(std::max({(a - oc).squaredNorm(), (b - oc).squaredNorm(), (c - oc).squaredNorm()}));
        for (int p = n.first; p < n.first + n.count; ++p) {
          const Tri& x = tris_[p];
          const V xc = (x.a + x.b + x.c) / 3;
          const double xrad =
              std::sqrt(std::max({(x.a - xc).squaredNorm(), (x.b - xc).squaredNorm(), (x.c - xc).squaredNorm()}));
          if ((xc - oc).norm() > xrad + orad + distance) continue;
          if (tri_within(x, a, b, c)) return true;
        }
      }
      continue;
    }
    // Split the bigger box (or the one that is not a leaf).
    if (m_leaf || (!n_leaf && nh.maxCoeff() >= mh.maxCoeff())) {
      stack.emplace_back(n.right, j);
      stack.emplace_back(n.left, j);
    } else {
      stack.emplace_back(i, m.right);
      stack.emplace_back(i, m.left);
    }
  }
  return false;
}

}  // namespace cellplan::collision
