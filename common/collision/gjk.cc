#include "common/collision/gjk.h"

#include <algorithm>
#include <cmath>

namespace cellplan::collision {
namespace {

using Vec = Eigen::Vector3d;

// The simplex of GJK: up to 4 points of the Minkowski difference A - B.
struct Simplex {
  Vec p[4];
  int n = 0;
};

// Closest point to the origin on triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5),
// with its barycentric weights; a degenerate triangle falls back to its edges.
Vec ClosestOnSegment(const Vec& a, const Vec& b, double w[2]) {
  const Vec ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp(-a.dot(ab) / len2, 0.0, 1.0) : 0.0;
  w[0] = 1 - t;
  w[1] = t;
  return a + t * ab;
}

Vec ClosestOnTriangle(const Vec& a, const Vec& b, const Vec& c, double w[3]) {
  const Vec ab = b - a, ac = c - a;
  const double d1 = ab.dot(-a), d2 = ac.dot(-a);
  if (d1 <= 0 && d2 <= 0) {
    w[0] = 1, w[1] = 0, w[2] = 0;
    return a;
  }
  const double d3 = ab.dot(-b), d4 = ac.dot(-b);
  if (d3 >= 0 && d4 <= d3) {
    w[0] = 0, w[1] = 1, w[2] = 0;
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0 && d1 - d3 > 0) {
    const double v = d1 / (d1 - d3);
    w[0] = 1 - v, w[1] = v, w[2] = 0;
    return a + v * ab;
  }
  const double d5 = ab.dot(-c), d6 = ac.dot(-c);
  if (d6 >= 0 && d5 <= d6) {
    w[0] = 0, w[1] = 0, w[2] = 1;
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0 && d2 - d6 > 0) {
    const double t = d2 / (d2 - d6);
    w[0] = 1 - t, w[1] = 0, w[2] = t;
    return a + t * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0 && (d4 - d3) + (d5 - d6) > 0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    w[0] = 0, w[1] = 1 - t, w[2] = t;
    return b + t * (c - b);
  }
  const double sum = va + vb + vc;
  if (sum > 0 && va >= 0 && vb >= 0 && vc >= 0) {
    w[0] = va / sum, w[1] = vb / sum, w[2] = vc / sum;
    return w[0] * a + w[1] * b + w[2] * c;
  }
  // Degenerate (collinear) triangle: the nearest of its edges.
  double best = INFINITY;
  Vec out = a;
  const Vec* v[3] = {&a, &b, &c};
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    double s[2];
    const Vec p = ClosestOnSegment(*v[i], *v[j], s);
    if (p.squaredNorm() < best) {
      best = p.squaredNorm();
      out = p;
      w[0] = w[1] = w[2] = 0;
      w[i] = s[0];
      w[j] = s[1];
    }
  }
  return out;
}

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
      const Vec v = ClosestOnSegment(s->p[0], s->p[1], w);
      Reduce(s, w);
      return v;
    }
    case 3: {
      const Vec v = ClosestOnTriangle(s->p[0], s->p[1], s->p[2], w);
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
    const Vec p = ClosestOnTriangle(s->p[f[0]], s->p[f[1]], s->p[f[2]], fw);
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
