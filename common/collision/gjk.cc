#include "common/collision/gjk.h"

#include <algorithm>
#include <cmath>

#include "common/collision/closest_point.h"

namespace cellplan::collision {
namespace {

using Vec = Eigen::Vector3d;

// The simplex of GJK: up to 4 points of the Minkowski difference A - B.
struct Simplex {
  Vec p[4];
  int n = 0;
};

// Keeps the simplex points of positive weight.
void Reduce(Simplex* s, const double* w) {
  Simplex r;
  for (int i = 0; i < s->n; ++i) {
    if (w[i] > 0) r.p[r.n++] = s->p[i];
  }
  if (r.n == 0) r.p[r.n++] = s->p[0];
  *s = r;
}

// The point of the simplex closest to the origin; the simplex reduced to the face holding it.
// Sets *inside when the origin lies in a full tetrahedron (the polytopes overlap).
Vec ClosestAndReduce(Simplex* s, bool* inside) {
  *inside = false;
  double w[4] = {0, 0, 0, 0};
  switch (s->n) {
    case 1: return s->p[0];
    case 2: {
      const Vec v = ClosestOnSegment(Vec::Zero(), s->p[0], s->p[1], w);
      Reduce(s, w);
      return v;
    }
    case 3: {
      const Vec v = ClosestOnTriangle(Vec::Zero(), s->p[0], s->p[1], s->p[2], w);
      Reduce(s, w);
      return v;
    }
    default: break;
  }
  const Vec& a = s->p[0];
  const Vec& b = s->p[1];
  const Vec& c = s->p[2];
  const Vec& d = s->p[3];
  const double vol = (b - a).cross(c - a).dot(d - a);
  const double scale = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (d - a).squaredNorm()});
  if (std::abs(vol) > 1e-12 * std::pow(scale, 1.5)) {
    // The origin is inside when it is on the inner side of all four faces.
    const Vec o = Vec::Zero();
    const auto same = [&](const Vec& p, const Vec& q, const Vec& r, const Vec& opposite) {
      const Vec n = (q - p).cross(r - p);
      return n.dot(o - p) * n.dot(opposite - p) >= 0;
    };
    if (same(a, b, c, d) && same(a, b, d, c) && same(a, c, d, b) && same(b, c, d, a)) {
      *inside = true;
      return Vec::Zero();
    }
  }
  // Outside (or flat): the nearest of the four faces.
  static constexpr int kFaces[4][3] = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  double best = INFINITY;
  Vec out = a;
  for (const auto& f : kFaces) {
    double fw[3];
    const Vec p = ClosestOnTriangle(Vec::Zero(), s->p[f[0]], s->p[f[1]], s->p[f[2]], fw);
    if (p.squaredNorm() < best) {
      best = p.squaredNorm();
      out = p;
      std::fill(w, w + 4, 0.0);
      for (int k = 0; k < 3; ++k) w[f[k]] = fw[k];
    }
  }
  Reduce(s, w);
  return out;
}

}  // namespace

bool ConvexHullsApart(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b,
                      const Eigen::Isometry3d& a_from_b, double margin, const Eigen::Vector3d& guess) {
  if (a.cols() == 0 || b.cols() == 0) return true;
  const Eigen::Matrix3d rot = a_from_b.linear();
  const Vec tr = a_from_b.translation();
  // Support points: A's vertex farthest along d; B's (placed in A's frame) farthest along d.
  const auto support_a = [&](const Vec& d) {
    Eigen::Index i;
    (d.transpose() * a).maxCoeff(&i);
    return Vec(a.col(i));
  };
  const auto support_b = [&](const Vec& d) {
    Eigen::Index i;
    (Vec(rot.transpose() * d).transpose() * b).maxCoeff(&i);
    return Vec(rot * b.col(i) + tr);
  };
  Vec v = guess.squaredNorm() > 1e-24 ? guess : Vec::UnitX();
  Simplex s;
  constexpr int kMaxIterations = 48;
  for (int it = 0; it < kMaxIterations; ++it) {
    // w: the point of A - B lowest along v. Every point x of A - B has x.v >= w.v, so the hulls
    // are at least w.v / |v| apart: the proof of "apart".
    const Vec w = support_a(-v) - support_b(v);
    const double vn = v.norm();
    if (w.dot(v) > (margin + 1e-12) * vn) return true;
    if (s.n > 0) {
      // v is a point of A - B now: the hulls are within |v| of each other.
      if (vn <= margin) return false;
      if (vn * vn - w.dot(v) <= 1e-10 * vn * vn) return false;  // converged short of a proof
    }
    s.p[s.n++] = w;
    bool inside = false;
    v = ClosestAndReduce(&s, &inside);
    if (inside || v.squaredNorm() < 1e-24) return false;  // the hulls overlap
  }
  return false;
}

}  // namespace cellplan::collision
