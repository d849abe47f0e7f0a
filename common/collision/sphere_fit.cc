#include "common/collision/sphere_fit.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <unordered_map>

#include "common/collision/mesh_bvh.h"
#include "common/status/status.h"

namespace cellplan::collision {
namespace {

// Uniform hash of points for radius queries.
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector3d>& points, double cell) : points_(points), cell_(cell) {
    for (int i = 0; i < static_cast<int>(points.size()); ++i) cells_[Key(Cell(points[i]))].push_back(i);
  }
  template <class F>
  void ForEachWithin(const Eigen::Vector3d& c, double r, const F& f) const {
    const Eigen::Vector3i lo = Cell(c - Eigen::Vector3d::Constant(r));
    const Eigen::Vector3i hi = Cell(c + Eigen::Vector3d::Constant(r));
    const double r2 = r * r;
    for (int x = lo.x(); x <= hi.x(); ++x) {
      for (int y = lo.y(); y <= hi.y(); ++y) {
        for (int z = lo.z(); z <= hi.z(); ++z) {
          auto it = cells_.find(Key({x, y, z}));
          if (it == cells_.end()) continue;
          for (int i : it->second) {
            if ((points_[i] - c).squaredNorm() <= r2) f(i);
          }
        }
      }
    }
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3d& p) const {
    return {static_cast<int>(std::floor(p.x() / cell_)), static_cast<int>(std::floor(p.y() / cell_)),
            static_cast<int>(std::floor(p.z() / cell_))};
  }
  static int64_t Key(const Eigen::Vector3i& c) {
    return (static_cast<int64_t>(c.x() & 0x1fffff) << 42) | (static_cast<int64_t>(c.y() & 0x1fffff) << 21) |
           static_cast<int64_t>(c.z() & 0x1fffff);
  }
  const std::vector<Eigen::Vector3d>& points_;
  double cell_;
  std::unordered_map<int64_t, std::vector<int>> cells_;
};

}  // namespace

double DistanceToSurface(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = INFINITY;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    best = std::min(best, PointTriangleDistanceSquared(p, mesh.vertices[t.x()], mesh.vertices[t.y()],
                                                       mesh.vertices[t.z()]));
  }
  return std::sqrt(best);
}

std::vector<Eigen::Vector3d> SampleSurface(const TriangleMesh& mesh, double spacing) {
  std::vector<Eigen::Vector3d> out(mesh.vertices.begin(), mesh.vertices.end());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d &a = mesh.vertices[t.x()], &b = mesh.vertices[t.y()], &c = mesh.vertices[t.z()];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
    if (n == 1) continue;  // the vertices already are the samples
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n - i; ++j) {
        if ((i == 0 && j == 0) || (i == n) || (j == n)) continue;  // vertices
        out.push_back(a + (b - a) * (static_cast<double>(i) / n) + (c - a) * (static_cast<double>(j) / n));
      }
    }
  }
  return out;
}

namespace {

// Generalised winding number of the mesh around p (Jacobson et al. 2013): the sum of the signed
// solid angles of the triangles over 4 pi. 1 inside a closed, outward-oriented mesh, 0 outside, and
// close to that for a mesh with small holes or cracks, where even-odd ray parity fails.
double WindingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double sum = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t.x()] - p, b = mesh.vertices[t.y()] - p, c = mesh.vertices[t.z()] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    sum += 2 * std::atan2(num, den);
  }
  return sum / (4 * M_PI);
}

}  // namespace

bool InsideMesh(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  // |w| > 1/2: either orientation of the triangles counts.
  return std::abs(WindingNumber(mesh, p)) > 0.5;
}

SphereSet FitSpheres(const TriangleMesh& mesh, const SphereFitOptions& o, const std::string& field) {
  if (mesh.triangles.empty()) ThrowInvalidArgument(field, "cannot fit spheres to an empty mesh");
  const std::vector<Eigen::Vector3d> samples = SampleSurface(mesh, o.sample_spacing);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  // Candidate centres: interior grid points, each with its inscribed radius.
  std::vector<Eigen::Vector3d> centre;
  std::vector<double> radius;
  for (double x = lo.x() + o.grid / 2; x < hi.x(); x += o.grid) {
    for (double y = lo.y() + o.grid / 2; y < hi.y(); y += o.grid) {
      for (double z = lo.z() + o.grid / 2; z < hi.z(); z += o.grid) {
        const Eigen::Vector3d p(x, y, z);
        if (!InsideMesh(mesh, p)) continue;
        centre.push_back(p);
        radius.push_back(DistanceToSurface(mesh, p) + o.padding);
      }
    }
  }
  // Which samples each candidate covers with `spare` to spare: every surface point lies in a
  // sub-triangle of the sampling grid with edges <= sample_spacing, so within sample_spacing / sqrt(3)
  // of one of its corners (the circumradius bound of a triangle whose largest angle is >= 60 deg).
  const double spare = o.sample_spacing / std::sqrt(3.0) + 1e-9;
  const double max_r = radius.empty() ? o.padding : *std::max_element(radius.begin(), radius.end());
  const PointGrid grid(samples, std::max(max_r, 0.01));
  std::vector<std::vector<int>> covers(centre.size());
  for (size_t c = 0; c < centre.size(); ++c) {
    grid.ForEachWithin(centre[c], radius[c] - spare, [&](int i) { covers[c].push_back(i); });
  }
  // Lazy greedy set cover.
  std::vector<char> covered(samples.size(), 0);
  size_t left = samples.size();
  std::priority_queue<std::pair<size_t, int>> queue;
  for (size_t c = 0; c < centre.size(); ++c) queue.emplace(covers[c].size(), static_cast<int>(c));
  SphereSet out;
  const auto add = [&out](const Eigen::Vector3d& c, double r) { out.Add(c.x(), c.y(), c.z(), r); };
  while (left > 0 && !queue.empty()) {
    auto [count, c] = queue.top();
    queue.pop();
    size_t fresh = 0;
    for (int i : covers[c]) fresh += covered[i] ? 0 : 1;
    if (fresh == 0) continue;
    if (fresh < count) {
      queue.emplace(fresh, c);  // stale: re-rank
      continue;
    }
    add(centre[c], radius[c]);
    for (int i : covers[c]) {
      if (!covered[i]) {
        covered[i] = 1;
        --left;
      }
    }
  }
  // Samples no interior candidate reaches (thin walls): a sphere of radius `padding` on the sample
  // itself, which reaches at most `padding` out of the surface.
  for (size_t i = 0; i < samples.size() && left > 0; ++i) {
    if (covered[i]) continue;
    const double r = o.padding;
    add(samples[i], r);
    grid.ForEachWithin(samples[i], r - spare, [&](int k) {
      if (!covered[k]) {
        covered[k] = 1;
        --left;
      }
    });
    if (!covered[i]) {
      covered[i] = 1;
      --left;
    }
  }
  return out;
}

double MeasurePadding(const SphereSet& s, const TriangleMesh& mesh, int directions) {
  double worst = 0;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int k = 0; k < s.size(); ++k) {
    const Eigen::Vector3d c(s.cx[k], s.cy[k], s.cz[k]);
    for (int d = 0; d < directions; ++d) {
      const double z = 1 - 2 * (d + 0.5) / directions, rho = std::sqrt(1 - z * z), phi = golden * d;
      const Eigen::Vector3d p = c + s.r[k] * Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z);
      bool interior = false;  // inside another sphere: not on the union's boundary
      for (int m = 0; m < s.size() && !interior; ++m) {
        if (m == k) continue;
        interior = (p - Eigen::Vector3d(s.cx[m], s.cy[m], s.cz[m])).norm() < s.r[m];
      }
      if (interior) continue;
      const double dist = DistanceToSurface(mesh, p);
      if (dist <= worst || InsideMesh(mesh, p)) continue;
      worst = dist;
    }
  }
  return worst;
}

}  // namespace cellplan::collision
