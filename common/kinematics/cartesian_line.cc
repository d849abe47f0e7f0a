#include "common/kinematics/cartesian_line.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"

namespace cellplan::kinematics {
namespace {

// Distance of p from the segment a-b.
double DistanceFromSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                           const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + u * ab - p).norm();
}

std::string At(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof buf, " at %.0f %% of the line", 100 * fraction);
  return buf;
}

}  // namespace

Eigen::Isometry3d Displaced(const RobotModel& robot, const Joints& q,
                            const Eigen::Vector3d& direction, double distance) {
  Eigen::Isometry3d t = ForwardKinematics(robot, q);
  t.pretranslate(direction.normalized() * distance);
  return t;
}

LineTrace TraceLine(const RobotModel& robot, const Joints& q0, const Eigen::Isometry3d& target,
                    const LineOptions& options) {
  LineTrace out;
  const Eigen::Isometry3d from = ForwardKinematics(robot, q0);
  const Eigen::Vector3d a = from.translation(), b = target.translation();
  const double length = (b - a).norm();
  const Eigen::Quaterniond r0(from.linear()), r1(target.linear());
  const double turn = r0.angularDistance(r1);
  // Steps bound both the TCP travel and the turn (0.02 rad per step).
  const int n = std::max(1, static_cast<int>(std::ceil(std::max(length / options.step, turn / 0.02))));
  const Eigen::Isometry3d base_inv = robot.base.inverse(Eigen::Isometry);
  const Eigen::Translation3d tcp_inv(0, 0, -robot.tcp_offset_z);
  out.q.reserve(n + 1);
  out.s.reserve(n + 1);
  out.q.push_back(q0);
  out.s.push_back(0);
  Joints q = q0;
  for (int i = 1; i <= n; ++i) {
    const double u = static_cast<double>(i) / n;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = r0.slerp(u, r1).toRotationMatrix();
    pose.translation() = a + u * (b - a);
    const Joints prev = q;
    if (!RefineOnChain(robot, base_inv * pose * tcp_inv, &q, 1e-10, 30)) {
      out.reason = "no joint solution follows the line" + At(u);
      return out;
    }
    const double jump = (q - prev).cwiseAbs().maxCoeff();
    if (jump > options.max_joint_step) {
      int j = 0;
      (q - prev).cwiseAbs().maxCoeff(&j);
      char buf[96];
      std::snprintf(buf, sizeof buf, "joint %d jumps %.3f rad in one %.1f mm step", j + 1, jump,
                    1000 * length / n);
      out.reason = buf + At(u) + " (a singularity or a branch change)";
      return out;
    }
    for (int j = 0; j < kDof && options.check_limits; ++j) {
      if (q[j] < robot.lower[j] || q[j] > robot.upper[j]) {
        out.reason = "joint " + std::to_string(j + 1) + " leaves its limits" + At(u);
        return out;
      }
    }
    // The sample and the joint-space midpoint before it (what an interpolating controller does).
    const Eigen::Isometry3d at = ForwardKinematics(robot, q);
    const Eigen::Vector3d mid = ForwardKinematics(robot, 0.5 * (prev + q)).translation();
    const double dev = std::max(DistanceFromSegment(at.translation(), a, b),
                                DistanceFromSegment(mid, a, b));
    out.max_deviation = std::max(out.max_deviation, dev);
    if (dev > options.max_deviation) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "the TCP leaves the line by %.2f mm", 1000 * dev);
      out.reason = buf + At(u);
      return out;
    }
    if (ComparePoses(at, pose).rotation > options.max_rotation_deviation) {
      out.reason = "the tool turns away from the line's orientation" + At(u);
      return out;
    }
    out.q.push_back(q);
    out.s.push_back(u * length);
  }
  out.ok = true;
  return out;
}

bool VisitDense(const LineTrace& trace, double max_joint_step,
                const std::function<bool(const Joints&)>& visit) {
  if (trace.q.empty()) return true;
  if (!visit(trace.q.front())) return false;
  for (size_t i = 1; i < trace.q.size(); ++i) {
    const Joints& a = trace.q[i - 1];
    const Joints& b = trace.q[i];
    const int m = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / max_joint_step)));
    for (int k = 1; k <= m; ++k)
      if (!visit(a + (b - a) * (static_cast<double>(k) / m))) return false;
  }
  return true;
}

}  // namespace cellplan::kinematics
