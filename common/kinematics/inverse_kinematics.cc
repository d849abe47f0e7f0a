#include "common/kinematics/inverse_kinematics.h"

#include <cmath>
#include <cstdio>

#include "common/kinematics/forward_kinematics.h"

namespace cellplan::kinematics {
namespace {

// Arguments of acos/asin a hair outside [-1, 1] come from rounding at the workspace boundary;
// beyond this they mean "out of reach".
constexpr double kClampSlack = 1e-9;
// Below this |sin q5| the wrist is singular: q4 and q6 turn about one axis and q6 = 0 is chosen.
constexpr double kWristSingular = 1e-10;

double WrapPi(double x) {
  // To (-pi, pi]; the inputs are sums of a few atan2 results, so a couple of steps suffice.
  if (!std::isfinite(x)) return x;  // NaN from a NaN pose: rejected by the FK check
  while (x > M_PI) x -= 2 * M_PI;
  while (x <= -M_PI) x += 2 * M_PI;
  return x;
}

bool SafeClamp(double* x, double slack = kClampSlack) {
  if (*x > 1 + slack || *x < -1 - slack || !std::isfinite(*x)) return false;
  *x = std::clamp(*x, -1.0, 1.0);
  return true;
}

const char* ReasonName(IkRejectReason r) {
  switch (r) {
    case IkRejectReason::kOutOfReach: return "out of reach";
    case IkRejectReason::kFkMiss: return "FK miss";
    case IkRejectReason::kJointLimit: return "joint limit";
  }
  return "?";
}

}  // namespace

const char* IkRejectReasonName(IkRejectReason reason) { return ReasonName(reason); }

int ClosedFormIk(const RobotModel& robot, const Eigen::Isometry3d& flange_in_base,
                 std::array<Joints, 8>* solutions, std::array<int, 8>* branches,
                 double reach_slack) {
  // Hawkins (2013), "Analytic Inverse Kinematics for the Universal Robots UR-5/UR-10 Arms", in DH
  // angles theta_i = q_i + theta_offset_i, with the products of DH matrices written out for the
  // fixed UR alphas (no matrix products, one sqrt/atan2 set per branch). Branch = 4 * shoulder +
  // 2 * wrist + elbow.
  const auto& dh = robot.dh;
  const Eigen::Matrix3d& r06 = flange_in_base.linear();
  const Eigen::Vector3d x6 = r06.col(0), y6 = r06.col(1), z6 = r06.col(2);
  const Eigen::Vector3d p06 = flange_in_base.translation();
  // d2 and d3 run along the parallel axes, so they add to the wrist offset d4.
  const double d1 = dh[0].d, d4 = dh[1].d + dh[2].d + dh[3].d, d5 = dh[4].d, d6 = dh[5].d;
  const double a2 = dh[1].a, a3 = dh[2].a;

  // Wrist centre (origin of frame 5).
  const Eigen::Vector3d p05 = p06 - d6 * z6;
  const double rxy = std::hypot(p05.x(), p05.y());
  if (!(rxy > std::abs(d4))) return 0;  // inside the cylinder around the base axis (or NaN)
  const double phi = std::atan2(p05.y(), p05.x());
  const double psi = std::acos(d4 / rxy);

  int n = 0;
  for (int i1 = 0; i1 < 2; ++i1) {
    const double th1 = phi + M_PI / 2 + (i1 == 0 ? psi : -psi);
    const double s1 = std::sin(th1), c1 = std::cos(th1);
    // w = R06^T (s1, -c1, 0) = (c6 s5, -s6 s5, c5): the joint-2 axis seen from the flange.
    const double wx = s1 * r06(0, 0) - c1 * r06(1, 0);
    const double wy = s1 * r06(0, 1) - c1 * r06(1, 1);
    const double wz = s1 * r06(0, 2) - c1 * r06(1, 2);
    const double s5abs = std::hypot(wx, wy);
    const bool singular = s5abs < kWristSingular;
    for (int i5 = 0; i5 < 2; ++i5) {
      const double sgn = (i5 == 0) ? 1.0 : -1.0;
      const double th5 = std::atan2(sgn * s5abs, wz);
      const double s5 = sgn * s5abs, c5 = wz;
      double th6, s6, c6;
      if (singular) {
        th6 = dh[5].theta_offset;  // q6 = 0 by convention
        s6 = std::sin(th6);
        c6 = std::cos(th6);
      } else {
        s6 = -sgn * wy / s5abs;
        c6 = sgn * wx / s5abs;
        th6 = std::atan2(s6, c6);
      }
      // Frame 4 in the base: z4 = -(s6 x6 + c6 y6), x4 = c5 (c6 x6 - s6 y6) - s5 z6,
      // origin p04 = p05 - d5 z4.
      const Eigen::Vector3d y5 = s6 * x6 + c6 * y6;
      const Eigen::Vector3d x4 = c5 * (c6 * x6 - s6 * y6) - s5 * z6;
      const Eigen::Vector3d p04 = p05 + d5 * y5;
      // In frame 1 (A1^-1 = Rx(-pi/2) Tz(-d1) Rz(-th1)): the planar 2R problem in x, y.
      const double x = c1 * p04.x() + s1 * p04.y();
      const double y = p04.z() - d1;
      const double th234 = std::atan2(x4.z(), c1 * x4.x() + s1 * x4.y());
      double c3 = (x * x + y * y - a2 * a2 - a3 * a3) / (2 * a2 * a3);
      if (!SafeClamp(&c3, reach_slack)) continue;  // the elbow cannot reach
      const double th3abs = std::acos(c3);
      const double s3abs = std::sqrt(std::max(0.0, 1 - c3 * c3));
      const double base_angle = std::atan2(y, x);
      for (int i3 = 0; i3 < 2; ++i3) {
        const double th3 = (i3 == 0) ? th3abs : -th3abs;
        const double s3 = (i3 == 0) ? s3abs : -s3abs;
        const double th2 = base_angle - std::atan2(a3 * s3, a2 + a3 * c3);
        const double th4 = th234 - th2 - th3;
        Joints& q = (*solutions)[n];
        const double th[kDof] = {th1, th2, th3, th4, th5, th6};
        for (int j = 0; j < kDof; ++j) q[j] = WrapPi(th[j] - dh[j].theta_offset);
        (*branches)[n] = 4 * i1 + 2 * i5 + i3;
        ++n;
      }
    }
  }
  return n;
}

namespace {

// A calibrated arm's nominal table misses by millimetres: near full stretch the nominal elbow may
// not reach where the true one does, so the seed is taken from the clamped elbow.
constexpr double kCalibratedReachSlack = 1e-2;

// Keeps each branch its own: the closed form is re-solved on a corrected target,
// T'_{k+1} = T * FK_true(q_k)^-1 * T'_k (the nominal-vs-true error moves slowly with q), taking the
// same branch each time, then Newton polishes to the rounding floor.
void RefineCalibrated(const RobotModel& robot, const Eigen::Isometry3d& flange, int branch, Joints* q) {
  Eigen::Isometry3d nominal_target = flange;
  std::array<Joints, 8> sols;
  std::array<int, 8> branches;
  for (int it = 0; it < 8; ++it) {
    const Eigen::Isometry3d reached = FlangeInBase(robot, *q);
    const PoseError e = ComparePoses(reached, flange);
    if (e.position < 1e-10 && e.rotation < 1e-10) break;
    nominal_target = flange * reached.inverse(Eigen::Isometry) * nominal_target;
    const Eigen::Isometry3d dh_target = robot.dh_base.inverse(Eigen::Isometry) * nominal_target *
                                        robot.dh_tool.inverse(Eigen::Isometry);
    const int n = ClosedFormIk(robot, dh_target, &sols, &branches, kCalibratedReachSlack);
    int pick = -1;
    for (int i = 0; i < n; ++i) pick = branches[i] == branch ? i : pick;
    if (pick < 0) break;
    Joints next = sols[pick];
    for (int j = 0; j < kDof; ++j) {
      next[j] += 2 * M_PI * std::round(((*q)[j] - next[j]) / (2 * M_PI));  // stay beside q
    }
    *q = next;
  }
  RefineOnChain(robot, flange, q);
  for (int j = 0; j < kDof; ++j) (*q)[j] = WrapPi((*q)[j]);
}

}  // namespace

bool RefineOnChain(const RobotModel& robot, const Eigen::Isometry3d& flange_in_base, Joints* q,
                   double tolerance, int max_iterations) {
  // Gauss-Newton with a tiny damping (defined at singular wrists) on the position and rotation
  // error of the flange. The closed-form seed of a calibrated UR is within millimetres, so a few
  // iterations reach the rounding floor.
  constexpr double kDamping = 1e-12;
  for (int it = 0; it <= max_iterations; ++it) {
    const Eigen::Isometry3d t = FlangeInBase(robot, *q);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = flange_in_base.translation() - t.translation();
    const Eigen::AngleAxisd aa(flange_in_base.linear() * t.linear().transpose());
    e.tail<3>() = aa.angle() * aa.axis();
    if (!e.allFinite()) return false;
    if (e.head<3>().norm() <= tolerance && e.tail<3>().norm() <= tolerance) return true;
    if (it == max_iterations) break;
    const Eigen::Matrix<double, 6, kDof> j = FlangeJacobian(robot, *q);
    const Eigen::Matrix<double, kDof, kDof> jtj =
        j.transpose() * j + kDamping * Eigen::Matrix<double, kDof, kDof>::Identity();
    *q += jtj.ldlt().solve(j.transpose() * e);
  }
  return false;
}

PoseError ComparePoses(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  PoseError e;
  e.position = (a.translation() - b.translation()).norm();
  const Eigen::Matrix3d r = a.linear().transpose() * b.linear();
  // Angle of r, stable near 0: atan2(|vee(r - r^T)| / 2, (trace - 1) / 2).
  const Eigen::Vector3d v(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  e.rotation = std::atan2(0.5 * v.norm(), 0.5 * (r.trace() - 1));
  return e;
}

IkResult SolveIk(const RobotModel& robot, const Eigen::Isometry3d& tcp_pose,
                 const IkOptions& options) {
  IkResult result;
  const Eigen::Isometry3d flange = robot.base.inverse(Eigen::Isometry) * tcp_pose *
                                   Eigen::Translation3d(0, 0, -robot.tcp_offset_z);
  std::array<Joints, 8> raw;
  std::array<int, 8> branches;
  // The closed form works in the DH frames: DH frame 6 in DH frame 0.
  const Eigen::Isometry3d dh_target = robot.dh_base.inverse(Eigen::Isometry) * flange *
                                      robot.dh_tool.inverse(Eigen::Isometry);
  const bool refined = robot.ik_solver == IkSolverKind::kUrClosedFormRefined;
  const int n = ClosedFormIk(robot, dh_target, &raw, &branches,
                             refined ? kCalibratedReachSlack : kClampSlack);
  if (refined) {
    for (int i = 0; i < n; ++i) RefineCalibrated(robot, flange, branches[i], &raw[i]);
  }
  if (n == 0) {
    IkRejection rej;
    rej.branch = -1;
    rej.reason = IkRejectReason::kOutOfReach;
    rej.detail = "out of reach: no closed-form solution for the pose";
    result.rejected.push_back(std::move(rej));
    return result;
  }
  // Branches the closed form skipped (elbow cannot reach) are out of reach.
  std::array<bool, 8> seen{};
  for (int i = 0; i < n; ++i) seen[branches[i]] = true;
  for (int b = 0; b < 8; ++b) {
    if (seen[b]) continue;
    IkRejection rej;
    rej.branch = b;
    rej.reason = IkRejectReason::kOutOfReach;
    rej.detail = "out of reach: the elbow cannot span the distance on this branch";
    result.rejected.push_back(std::move(rej));
  }

  result.solutions.reserve(static_cast<size_t>(n) * 32);
  for (int i = 0; i < n; ++i) {
    const Joints& q = raw[i];
    const PoseError err = ComparePoses(FlangeInBase(robot, q), flange);
    if (!(err.position <= options.position_tolerance) ||
        !(err.rotation <= options.rotation_tolerance)) {
      IkRejection rej;
      rej.branch = branches[i];
      rej.reason = IkRejectReason::kFkMiss;
      rej.q = q;
      char buf[160];
      std::snprintf(buf, sizeof buf, "FK miss: position error %.3g m, rotation error %.3g rad",
                    err.position, err.rotation);
      rej.detail = buf;
      result.rejected.push_back(std::move(rej));
      continue;
    }
    // Every +-2pi variant of each joint inside the limits, as a Cartesian product.
    std::array<std::array<double, 8>, kDof> values;
    std::array<int, kDof> counts{};
    int violating = -1;
    for (int j = 0; j < kDof; ++j) {
      const double lo = robot.lower[j], hi = robot.upper[j];
      // Smallest k with q + 2 pi k >= lo.
      int k = static_cast<int>(std::ceil((lo - q[j]) / (2 * M_PI) - 1e-12));
      for (;; ++k) {
        const double v = q[j] + 2 * M_PI * k;
        if (v < lo - 1e-12) continue;
        if (v > hi + 1e-12 || counts[j] == 8) break;
        values[j][counts[j]++] = std::clamp(v, lo, hi);
      }
      if (counts[j] == 0 && violating < 0) violating = j;
    }
    if (violating >= 0) {
      IkRejection rej;
      rej.branch = branches[i];
      rej.reason = IkRejectReason::kJointLimit;
      rej.q = q;
      char buf[200];
      std::snprintf(buf, sizeof buf, "joint limit: %s = %.4f rad has no 2pi variant in [%.4f, %.4f]",
                    robot.joint_names[violating].empty() ? ("joint " + std::to_string(violating + 1)).c_str()
                                                         : robot.joint_names[violating].c_str(),
                    q[violating], robot.lower[violating], robot.upper[violating]);
      rej.detail = buf;
      result.rejected.push_back(std::move(rej));
      continue;
    }
    std::array<int, kDof> idx{};
    while (true) {
      IkSolution s;
      s.branch = branches[i];
      for (int j = 0; j < kDof; ++j) s.q[j] = values[j][idx[j]];
      result.solutions.push_back(s);
      int j = kDof - 1;
      while (j >= 0 && ++idx[j] == counts[j]) idx[j--] = 0;
      if (j < 0) break;
    }
  }
  return result;
}

}  // namespace cellplan::kinematics
