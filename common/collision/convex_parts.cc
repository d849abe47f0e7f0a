#include "common/collision/convex_parts.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <numeric>

#include "common/collision/convex_hull.h"
#include "common/collision/gjk.h"

namespace cellplan::collision {
namespace {

// Cut positions: these quantiles of the centroids' projections on each axis.
constexpr int kQuantiles = 7;
// Cuts are ranked by the boxes of the two sides (along the part's principal axes: cheap); the best
// few are scored by the hulls' volume (a Qhull call costs ~0.1 ms).
constexpr size_t kHullScored = 3;
// A cut is taken only when it removes at least this share of the part's hull volume.
constexpr double kMinGain = 0.05;

struct Candidate {
  ConvexParts::Part part;
  // Its best cut (empty when none helps) and the volume it removes.
  std::vector<int> left, right;
  ConvexHull left_hull, right_hull;
  double gain = 0;  // hull volume removed
};

ConvexHull HullOfTriangles(const std::vector<Eigen::Vector3d>& vertices,
                           const std::vector<Eigen::Vector3i>& triangles, const std::vector<int>& tris) {
  std::vector<int> ids;
  ids.reserve(tris.size() * 3);
  for (int t : tris) {
    for (int k = 0; k < 3; ++k) ids.push_back(triangles[t][k]);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<Eigen::Vector3d> points;
  points.reserve(ids.size());
  for (int i : ids) points.push_back(vertices[i]);
  return HullOf(points);
}

ConvexParts::Part PartFromHull(const ConvexHull& hull, std::vector<int> tris) {
  ConvexParts::Part p;
  p.triangles = std::move(tris);
  p.volume = hull.volume;
  p.vertices.resize(3, static_cast<Eigen::Index>(hull.vertices.size()));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (size_t i = 0; i < hull.vertices.size(); ++i) {
    p.vertices.col(static_cast<Eigen::Index>(i)) = hull.vertices[i];
    lo = lo.cwiseMin(hull.vertices[i]);
    hi = hi.cwiseMax(hull.vertices[i]);
  }
  p.centre = hull.vertices.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d((lo + hi) / 2);
  for (const auto& v : hull.vertices) p.radius = std::max(p.radius, (v - p.centre).norm());
  return p;
}

// The part of `tris` and its best cut.
Candidate Evaluate(const std::vector<Eigen::Vector3d>& vertices,
                   const std::vector<Eigen::Vector3i>& triangles, std::vector<int> tris,
                   const ConvexHull& hull) {
  Candidate c;
  c.part = PartFromHull(hull, std::move(tris));
  const std::vector<int>& ts = c.part.triangles;
  if (ts.size() < 2 || hull.volume <= 0) return c;
  std::vector<Eigen::Vector3d> centroid(ts.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < ts.size(); ++i) {
    const Eigen::Vector3i& t = triangles[ts[i]];
    centroid[i] = (vertices[t[0]] + vertices[t[1]] + vertices[t[2]]) / 3;
    mean += centroid[i];
  }
  mean /= static_cast<double>(ts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : centroid) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  std::vector<Eigen::Vector3d> axes = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                       Eigen::Vector3d::UnitZ()};
  for (int k = 0; k < 3; ++k) axes.push_back(eig.eigenvectors().col(k));
  // Every candidate cut, with the volume of the two sides' boxes in the principal frame.
  const Eigen::Matrix3d frame = eig.eigenvectors();
  const auto box_volume = [&](const std::vector<int>& side) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    for (int t : side) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d p = frame.transpose() * vertices[triangles[t][k]];
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
    return (hi - lo).prod();
  };
  struct Cut {
    double box = 0;
    std::vector<int> left, right;
  };
  std::vector<Cut> cuts;
  std::vector<int> order(ts.size());
  std::vector<double> proj(ts.size());
  for (const Eigen::Vector3d& axis : axes) {
    for (size_t i = 0; i < ts.size(); ++i) proj[i] = centroid[i].dot(axis);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return proj[x] < proj[y]; });
    for (int q = 1; q <= kQuantiles; ++q) {
      const size_t at = ts.size() * q / (kQuantiles + 1);
      if (at == 0 || at >= ts.size()) continue;
      Cut cut;
      for (size_t i = 0; i < ts.size(); ++i) (i < at ? cut.left : cut.right).push_back(ts[order[i]]);
      std::sort(cut.left.begin(), cut.left.end());
      std::sort(cut.right.begin(), cut.right.end());
      cut.box = box_volume(cut.left) + box_volume(cut.right);
      cuts.push_back(std::move(cut));
    }
  }
  std::stable_sort(cuts.begin(), cuts.end(), [](const Cut& x, const Cut& y) { return x.box < y.box; });
  for (size_t k = 0; k < cuts.size() && k < kHullScored; ++k) {
    ConvexHull lh = HullOfTriangles(vertices, triangles, cuts[k].left);
    ConvexHull rh = HullOfTriangles(vertices, triangles, cuts[k].right);
    const double gain = hull.volume - lh.volume - rh.volume;
    if (gain > c.gain) {
      c.gain = gain;
      c.left = std::move(cuts[k].left);
      c.right = std::move(cuts[k].right);
      c.left_hull = std::move(lh);
      c.right_hull = std::move(rh);
    }
  }
  return c;
}

}  // namespace

ConvexParts::ConvexParts(const std::vector<Eigen::Vector3d>& vertices,
                         const std::vector<Eigen::Vector3i>& triangles, int max_parts) {
  if (triangles.empty()) return;
  std::vector<int> all(triangles.size());
  std::iota(all.begin(), all.end(), 0);
  std::vector<Candidate> parts;
  parts.push_back(Evaluate(vertices, triangles, all, HullOfTriangles(vertices, triangles, all)));
  while (static_cast<int>(parts.size()) < max_parts) {
    size_t best = parts.size();
    for (size_t i = 0; i < parts.size(); ++i) {
      const Candidate& c = parts[i];
      if (c.left.empty() || c.gain < kMinGain * c.part.volume) continue;
      if (best == parts.size() || c.gain > parts[best].gain) best = i;
    }
    if (best == parts.size()) break;
    Candidate c = std::move(parts[best]);
    parts[best] = Evaluate(vertices, triangles, std::move(c.left), c.left_hull);
    parts.push_back(Evaluate(vertices, triangles, std::move(c.right), c.right_hull));
  }
  for (Candidate& c : parts) parts_.push_back(std::move(c.part));
}

bool ConvexPartsApart(const ConvexParts& a, const Eigen::Isometry3d& a_from_b, const ConvexParts& b,
                      double margin) {
  for (const ConvexParts::Part& pb : b.parts()) {
    const Eigen::Vector3d cb = a_from_b * pb.centre;
    for (const ConvexParts::Part& pa : a.parts()) {
      const Eigen::Vector3d gap = pa.centre - cb;
      if (gap.norm() > pa.radius + pb.radius + margin) continue;
      if (!ConvexHullsApart(pa.vertices, pb.vertices, a_from_b, margin, gap)) return false;
    }
  }
  return true;
}

bool ConvexPartsApartFromBox(const ConvexParts& a, const Eigen::Isometry3d& a_from_box,
                             const Eigen::Vector3d& half, double margin) {
  // The box grown by the margin along its axes, as the exact box-mesh check grows it (MeshBvh::
  // BoxHits; conservative at its edges and corners), then apart means not touching it.
  const Eigen::Vector3d grown = half + Eigen::Vector3d::Constant(margin);
  Eigen::Matrix<double, 3, 8> corners;
  for (int i = 0; i < 8; ++i) {
    corners.col(i) = Eigen::Vector3d(i & 1 ? grown.x() : -grown.x(), i & 2 ? grown.y() : -grown.y(),
                                     i & 4 ? grown.z() : -grown.z());
  }
  const Eigen::Matrix3Xd box = corners;
  const Eigen::Vector3d cb = a_from_box.translation();
  const double rb = grown.norm();
  for (const ConvexParts::Part& pa : a.parts()) {
    const Eigen::Vector3d gap = pa.centre - cb;
    if (gap.norm() > pa.radius + rb) continue;
    if (!ConvexHullsApart(pa.vertices, box, a_from_box, 0.0, gap)) return false;
  }
  return true;
}

}  // namespace cellplan::collision
