#include "services/path/lib/path_velocity.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cellplan::path {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// |q'_j| below this: joint j does not constrain u (it still bounds x through q''_j).
constexpr double kTiny = 1e-12;

// The constraints of one grid interval [s_i, s_{i+1}] in (x = x_i, u = u_i): the joint
// accelerations at both of its ends, q'(s_i) u + q''(s_i) x and, with x_{i+1} = x + 2 h u,
// (q'(s_{i+1}) + 2 h q''(s_{i+1})) u + q''(s_{i+1}) x. Each row r and joint j bounds u to
// [lo_rj(x), hi_rj(x)], linear in x. Imposing both ends leaves only a second-order excess
// inside an arc's interval.
struct Stage {
  Joints dq[2], ddq[2];
  Joints A;
  double x_max = kInf;  // the velocity limit at s_i and the acceleration-limited curve
  // The bound lo (upper = false) or hi (upper = true) of row r, joint j: alpha + beta x.
  bool Bound(int r, int j, bool upper, double* alpha, double* beta) const {
    const double d = dq[r][j];
    if (std::abs(d) < kTiny) return false;
    *alpha = ((d > 0) == upper ? A[j] : -A[j]) / d;
    *beta = -ddq[r][j] / d;
    return true;
  }
  double Lo(double x) const {
    double lo = -kInf, al, be;
    for (int r = 0; r < 2; ++r)
      for (int j = 0; j < kDof; ++j)
        if (Bound(r, j, false, &al, &be)) lo = std::max(lo, al + be * x);
    return lo;
  }
  double Hi(double x) const {
    double hi = kInf, al, be;
    for (int r = 0; r < 2; ++r)
      for (int j = 0; j < kDof; ++j)
        if (Bound(r, j, true, &al, &be)) hi = std::min(hi, al + be * x);
    return hi;
  }
};

// Largest x for which some u satisfies every row's acceleration bounds (the maximum velocity
// curve of the acceleration constraints): lo_a(x) <= hi_b(x) for every pair of bounds.
double AccelMaxX(const Stage& st) {
  double x = kInf;
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < kDof; ++j) {
      double al, be;
      if (!st.Bound(r, j, false, &al, &be)) {
        // A joint that does not move along the path here: only its centripetal term counts.
        if (std::abs(st.ddq[r][j]) > kTiny) x = std::min(x, st.A[j] / std::abs(st.ddq[r][j]));
        continue;
      }
      for (int r2 = 0; r2 < 2; ++r2) {
        for (int k = 0; k < kDof; ++k) {
          double ga, de;
          if ((r2 == r && k == j) || !st.Bound(r2, k, true, &ga, &de)) continue;
          const double coef = be - de, rhs = ga - al;
          if (coef > 0) x = std::min(x, std::max(0.0, rhs) / coef);
        }
      }
    }
  }
  return x;
}

}  // namespace

void SpeedProfile::At(double tq, double* s_out, double* sd, double* sdd, size_t* interval) const {
  const size_t n = s.size();
  if (tq <= 0 || n < 2) {
    *s_out = s.empty() ? 0 : s.front();
    *sd = 0;
    *sdd = u.empty() ? 0 : u.front();
    *interval = 0;
    return;
  }
  if (tq >= duration) {
    *s_out = s.back();
    *sd = 0;
    *sdd = 0;
    *interval = n - 2;
    return;
  }
  size_t i = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), tq) - t.begin());
  i = std::clamp<size_t>(i, 1, n - 1) - 1;
  const double tau = tq - t[i], v0 = std::sqrt(x[i]);
  *s_out = std::min(s[i + 1], s[i] + v0 * tau + 0.5 * u[i] * tau * tau);
  *sd = std::max(0.0, v0 + u[i] * tau);
  *sdd = u[i];
  *interval = i;
}

SpeedProfile TimeOptimalSpeed(const BlendedPath& path, const Joints& v_max, const Joints& a_max,
                              const SpeedProfileOptions& options) {
  SpeedProfile prof;
  const auto& pieces = path.Pieces();
  // The grid: every piece boundary, at least two intervals per piece (one interval between two
  // stops could not be traversed with constant u).
  std::vector<Stage> st;
  for (size_t p = 0; p < pieces.size(); ++p) {
    const PathPiece& pc = pieces[p];
    int m = static_cast<int>(std::ceil(pc.length / options.line_step));
    if (pc.arc) m = std::max(m, static_cast<int>(std::ceil(pc.length / pc.radius / options.arc_step)));
    m = std::max(m, 2);
    const double margin = pc.arc ? options.limit_margin : 1.0;
    const double h = pc.length / m;
    for (int k = 0; k < m; ++k) {
      const double s = pc.s0 + pc.length * k / m;
      Stage g;
      pc.Eval(s, nullptr, &g.dq[0], &g.ddq[0]);
      pc.Eval(s + h, nullptr, &g.dq[1], &g.ddq[1]);
      g.dq[1] += 2 * h * g.ddq[1];
      g.A = a_max * margin;
      // On a line q'' = 0: the acceleration bounds do not depend on x.
      if (pc.arc) g.x_max = AccelMaxX(g);
      for (int j = 0; j < kDof; ++j) {
        const double d = std::abs(g.dq[0][j]);
        if (d > kTiny) g.x_max = std::min(g.x_max, (margin * v_max[j] / d) * (margin * v_max[j] / d));
      }
      prof.s.push_back(s);
      prof.piece.push_back(static_cast<int>(p));
      st.push_back(g);
    }
  }
  prof.s.push_back(path.Length());
  const size_t n = prof.s.size();
  std::vector<double> cap(n, kInf);
  for (size_t i = 0; i + 1 < n; ++i) cap[i] = st[i].x_max;
  cap[0] = 0;
  cap[n - 1] = 0;
  for (double sp : path.Stops()) {
    const size_t i = static_cast<size_t>(std::lower_bound(prof.s.begin(), prof.s.end(), sp - 1e-12) -
                                         prof.s.begin());
    if (i < n) cap[i] = 0;
  }
  // Backward: K[i] = largest x at i from which the stop at the end stays reachable.
  std::vector<double> K(n, 0.0);
  for (size_t i = n - 1; i-- > 0;) {
    const Stage& g = st[i];
    const double h = prof.s[i + 1] - prof.s[i];
    double k = cap[i];
    // lo(x) <= (K[i+1] - x) / (2h) for every bound lo = alpha + beta x.
    for (int r = 0; r < 2 && k > 0; ++r) {
      for (int j = 0; j < kDof; ++j) {
        double alpha, beta;
        if (!g.Bound(r, j, false, &alpha, &beta)) continue;
        const double coef = beta + 1 / (2 * h), rhs = K[i + 1] / (2 * h) - alpha;
        if (coef > 0) k = std::min(k, std::max(0.0, rhs / coef));
      }
    }
    K[i] = std::max(0.0, k);
  }
  // Forward: the largest admissible u that keeps x inside the next controllable set.
  prof.x.assign(n, 0.0);
  prof.u.assign(n - 1, 0.0);
  prof.t.assign(n, 0.0);
  for (size_t i = 0; i + 1 < n; ++i) {
    const double h = prof.s[i + 1] - prof.s[i];
    const double xi = prof.x[i];
    double u = std::min(st[i].Hi(xi), (K[i + 1] - xi) / (2 * h));
    double xn = std::clamp(xi + 2 * h * u, 0.0, K[i + 1]);
    prof.x[i + 1] = xn;
    prof.u[i] = (xn - xi) / (2 * h);
    const double vsum = std::sqrt(xi) + std::sqrt(xn);
    prof.t[i + 1] = prof.t[i] + (vsum > 0 ? 2 * h / vsum : 0);
  }
  prof.duration = prof.t.back();
  return prof;
}

}  // namespace cellplan::path
