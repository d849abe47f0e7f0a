#include "services/path/lib/dense_validator.h"

#include <algorithm>
#include <cmath>

namespace cellplan::path {

std::vector<double> DenseSamples(const PlanningSpace& space, const Joints& a, const Joints& b,
                                 const DenseCheckOptions& options) {
  const double joint_span = (b - a).cwiseAbs().maxCoeff();
  const int n = std::max(1, static_cast<int>(std::ceil(joint_span / options.max_joint_step)));
  std::vector<double> s;
  s.reserve(n);
  if (!space.tcp) {
    for (int i = 1; i < n; ++i) s.push_back(static_cast<double>(i) / n);
    return s;
  }
  // The TCP is evaluated once per group of kGroup joint steps (2 deg), not at every one: FK costs
  // about a quarter of a collision check. Over 2 deg the TCP curve is nearly straight, so the
  // group's chord, with a 10 % margin for the curvature and the uneven speed along it, sets how
  // finely the group is split; never coarser than the joint step.
  constexpr int kGroup = 4;
  constexpr double kChordMargin = 1.1;
  Eigen::Vector3d prev = space.tcp(a);
  for (int i0 = 0; i0 < n; i0 += kGroup) {
    const int i1 = std::min(n, i0 + kGroup);
    const double s0 = static_cast<double>(i0) / n, s1 = static_cast<double>(i1) / n;
    const Eigen::Vector3d cur = space.tcp(a + s1 * (b - a));
    const int m = std::max(i1 - i0, static_cast<int>(std::ceil(kChordMargin * (cur - prev).norm() /
                                                                 options.max_tcp_step)));
    for (int j = 1; j < m; ++j) s.push_back(s0 + (s1 - s0) * j / m);
    if (i1 < n) s.push_back(s1);
    prev = cur;
  }
  return s;
}

namespace {

// `check_a` false: the caller has checked a already (CheckPath: the previous segment's end).
MotionCheck CheckMotionImpl(const PlanningSpace& space, const Joints& a, const Joints& b,
                            const DenseCheckOptions& options, bool check_a) {
  MotionCheck result;
  auto check = [&](const Joints& q) {
    ++result.states_checked;
    StateCheck c = space.check(q);
    if (!c.valid) {
      result.valid = false;
      result.q_fail = q;
      result.failure = std::move(c);
    }
    return result.valid;
  };
  if ((check_a && !check(a)) || !check(b)) return result;
  const std::vector<double> s = DenseSamples(space, a, b, options);
  const int n = static_cast<int>(s.size());
  if (n == 0) return result;
  // Bisection (coarse to fine) order over the sample indices: stride halves each round.
  int stride = 1;
  while (stride * 2 <= n) stride *= 2;
  std::vector<char> done(n, 0);
  for (; stride >= 1; stride /= 2) {
    for (int i = stride - 1; i < n; i += stride) {
      if (done[i]) continue;
      done[i] = 1;
      if (!check(a + s[i] * (b - a))) return result;
    }
  }
  return result;
}

}  // namespace

MotionCheck CheckMotion(const PlanningSpace& space, const Joints& a, const Joints& b,
                        const DenseCheckOptions& options) {
  return CheckMotionImpl(space, a, b, options, true);
}

MotionCheck CheckPath(const PlanningSpace& space, const std::vector<Joints>& path,
                      const DenseCheckOptions& options) {
  MotionCheck total;
  if (path.size() == 1) {
    StateCheck c = space.check(path[0]);
    total.states_checked = 1;
    if (!c.valid) {
      total.valid = false;
      total.q_fail = path[0];
      total.failure = c;
    }
    return total;
  }
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    MotionCheck m = CheckMotionImpl(space, path[i], path[i + 1], options, i == 0);
    total.states_checked += m.states_checked;
    if (!m.valid) {
      m.states_checked = total.states_checked;
      return m;
    }
  }
  return total;
}

}  // namespace cellplan::path
