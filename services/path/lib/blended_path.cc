#include "services/path/lib/blended_path.h"

#include <algorithm>
#include <cmath>

namespace cellplan::path {
namespace {

// Below this angle two segments are treated as collinear (no blend, no stop); above pi minus it
// as a reversal (stop: a blend circle would have radius 0).
constexpr double kCollinear = 1e-9;
constexpr double kReversal = 1e-6;
// Blends shorter than this (rad of path) are not worth an arc: the corner becomes a stop.
constexpr double kMinBlend = 1e-7;

}  // namespace

void PathPiece::Eval(double s, Joints* q, Joints* dq, Joints* ddq) const {
  const double u = std::clamp(s - s0, 0.0, length);
  if (!arc) {
    if (q) *q = p0 + dir * u;
    if (dq) *dq = dir;
    if (ddq) ddq->setZero();
    return;
  }
  const double phi = u / radius, c = std::cos(phi), sn = std::sin(phi);
  if (q) *q = center + radius * (c * x + sn * y);
  if (dq) *dq = -sn * x + c * y;
  if (ddq) *ddq = -(c * x + sn * y) / radius;
}

BlendedPath::BlendedPath(const std::vector<Joints>& w, const std::vector<double>& deviation) {
  const size_t n = w.size();
  arc_of_waypoint_.assign(n, -1);
  // Blend length l[i] along each of waypoint i's segments (0: none).
  std::vector<double> l(n, 0.0);
  std::vector<char> sharp(n, 0);
  for (size_t i = 1; i + 1 < n; ++i) {
    const Joints in = w[i] - w[i - 1], out = w[i + 1] - w[i];
    const double lin = in.norm(), lout = out.norm();
    const double cosang = std::clamp(in.dot(out) / (lin * lout), -1.0, 1.0);
    const double angle = std::acos(cosang);
    if (angle < kCollinear) continue;
    if (angle > M_PI - kReversal || deviation[i] <= 0) {
      sharp[i] = 1;
      continue;
    }
    const double half = angle / 2;
    // A segment shared with another blend gives each half of it; the first and the last segment
    // serve one blend only and may be used whole.
    const double cap_in = i == 1 ? lin : lin / 2, cap_out = i + 2 == n ? lout : lout / 2;
    l[i] = std::min({cap_in, cap_out, deviation[i] * std::sin(half) / (1 - std::cos(half))});
    if (l[i] < kMinBlend) {
      l[i] = 0;
      sharp[i] = 1;
    }
  }
  double s = 0;
  Joints from = w[0];
  auto add_line = [&](const Joints& to) {
    const double len = (to - from).norm();
    if (len <= 0) return;
    PathPiece p;
    p.s0 = s;
    p.length = len;
    p.p0 = from;
    p.dir = (to - from) / len;
    pieces_.push_back(p);
    s += len;
    from = to;
  };
  for (size_t i = 1; i + 1 < n; ++i) {
    if (l[i] == 0) {
      add_line(w[i]);
      if (sharp[i]) stops_.push_back(s);
      continue;
    }
    const Joints y1 = (w[i] - w[i - 1]).normalized(), y2 = (w[i + 1] - w[i]).normalized();
    const double angle = std::acos(std::clamp(y1.dot(y2), -1.0, 1.0));
    const double r = l[i] / std::tan(angle / 2);
    const Joints start = w[i] - l[i] * y1;
    add_line(start);
    PathPiece a;
    a.arc = true;
    a.s0 = s;
    a.radius = r;
    a.center = w[i] + (y2 - y1).normalized() * (r / std::cos(angle / 2));
    a.x = (start - a.center).normalized();
    a.y = y1;
    a.length = r * angle;
    arc_of_waypoint_[i] = static_cast<int>(pieces_.size());
    pieces_.push_back(a);
    s += a.length;
    from = w[i] + l[i] * y2;
  }
  add_line(w[n - 1]);
  length_ = s;
}

size_t BlendedPath::PieceAt(double s) const {
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), s,
                             [](double v, const PathPiece& p) { return v < p.s0; });
  return it == pieces_.begin() ? 0 : static_cast<size_t>(it - pieces_.begin()) - 1;
}

void BlendedPath::Eval(double s, Joints* q, Joints* dq, Joints* ddq) const {
  pieces_[PieceAt(s)].Eval(s, q, dq, ddq);
}

}  // namespace cellplan::path
