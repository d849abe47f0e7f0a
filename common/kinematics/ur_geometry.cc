#include "common/kinematics/ur_geometry.h"

#include <cmath>
#include <random>
#include <sstream>

#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/status/status.h"

namespace cellplan::kinematics {
namespace {

constexpr double kAlpha[kDof] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
// Axes closer to parallel than this (sin of the angle) take the common normal through the previous
// origin: exact for parallel axes, and the nominal geometry for a calibrated arm's near-parallel ones.
constexpr double kParallelSin = 0.05;
constexpr double kExactTol = 1e-9;
constexpr double kNominalPosTol = 0.02;  // m
constexpr double kNominalRotTol = 0.05;  // rad

std::string Num(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

Eigen::Vector3d Perpendicular(const Eigen::Vector3d& v, const Eigen::Vector3d& z) {
  Eigen::Vector3d p = v - v.dot(z) * z;
  if (p.norm() < 1e-9) p = z.unitOrthogonal();
  return p.normalized();
}

Eigen::Isometry3d Frame(const Eigen::Vector3d& origin, const Eigen::Vector3d& x,
                        const Eigen::Vector3d& z) {
  Eigen::Isometry3d f = Eigen::Isometry3d::Identity();
  f.linear().col(0) = x;
  f.linear().col(1) = z.cross(x);
  f.linear().col(2) = z;
  f.translation() = origin;
  return f;
}

double SignedAngle(const Eigen::Vector3d& from, const Eigen::Vector3d& to, const Eigen::Vector3d& axis) {
  return std::atan2(from.cross(to).dot(axis), from.dot(to));
}

Eigen::Isometry3d DhFlange(const UrFit& fit, const Joints& q) {
  Eigen::Isometry3d t = fit.dh_base;
  for (int i = 0; i < kDof; ++i) t = t * DhTransform(fit.dh[i], q[i]);
  return t * fit.dh_tool;
}

void MeasureAgreement(const KinematicChain& chain, UrFit* fit) {
  RobotModel probe;
  probe.chain = chain;
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  fit->max_position_error = fit->max_rotation_error = 0;
  for (int k = 0; k < 200; ++k) {
    Joints q;
    for (int j = 0; j < kDof; ++j) q[j] = u(rng);
    const PoseError e = ComparePoses(FlangeInBase(probe, q), DhFlange(*fit, q));
    fit->max_position_error = std::max(fit->max_position_error, e.position);
    fit->max_rotation_error = std::max(fit->max_rotation_error, e.rotation);
  }
}

}  // namespace

UrFit FitUrGeometry(const KinematicChain& chain, const std::string& field) {
  // Joint axes at q = 0 in the base frame: joint i turns about axis_i through its child frame.
  std::array<Eigen::Vector3d, kDof> p, z;
  Eigen::Isometry3d f = chain.root;
  for (int i = 0; i < kDof; ++i) {
    f = f * chain.joints[i].origin;
    p[i] = f.translation();
    z[i] = (f.linear() * chain.joints[i].axis).normalized();
  }
  const Eigen::Isometry3d flange = f * chain.tip;

  // What the UR geometry needs: axes 2, 3, 4 parallel, 1 perpendicular to 2, 5 to 4, 6 to 5.
  const auto angle = [&](int a, int b) { return std::atan2(z[a].cross(z[b]).norm(), z[a].dot(z[b])); };
  const std::pair<int, int> parallel[] = {{1, 2}, {2, 3}};
  for (const auto& [a, b] : parallel) {
    if (std::sin(angle(a, b)) > kParallelSin) {
      ThrowInvalidArgument(field, "not a UR-family geometry: joint " + std::to_string(a + 1) +
                                      " and joint " + std::to_string(b + 1) + " axes are " +
                                      Num(angle(a, b)) +
                                      " rad from parallel (the supported IK needs three parallel "
                                      "axes 2, 3, 4, as Universal Robots arms have)");
    }
  }
  const std::pair<int, int> perpendicular[] = {{0, 1}, {3, 4}, {4, 5}};
  for (const auto& [a, b] : perpendicular) {
    if (std::abs(std::cos(angle(a, b))) > kParallelSin) {
      ThrowInvalidArgument(field, "not a UR-family geometry: joint " + std::to_string(a + 1) +
                                      " and joint " + std::to_string(b + 1) + " axes are at " +
                                      Num(angle(a, b)) + " rad, not perpendicular (the supported "
                                      "IK is the Universal Robots geometry)");
    }
  }

  UrFit fit;
  // DH frame 0: z along axis 1 through the point of it nearest the base origin; x from the base x.
  Eigen::Vector3d o = p[0] - p[0].dot(z[0]) * z[0];
  Eigen::Vector3d x = Perpendicular(Eigen::Vector3d::UnitX(), z[0]);
  fit.dh_base = Frame(o, x, z[0]);
  for (int r = 0; r < kDof - 1; ++r) {
    const Eigen::Vector3d& zr = z[r];
    const Eigen::Vector3d& zn = z[r + 1];
    const Eigen::Vector3d& pn = p[r + 1];
    Eigen::Vector3d ca, cb;
    const Eigen::Vector3d cross = zr.cross(zn);
    if (cross.norm() < kParallelSin) {
      ca = o;
      cb = pn + (o - pn).dot(zn) * zn;
    } else {
      // Closest points of the lines (o, zr) and (pn, zn).
      const Eigen::Vector3d w = o - pn;
      const double b = zr.dot(zn), d = zr.dot(w), e = zn.dot(w), den = 1 - b * b;
      const double s = (b * e - d) / den, t = (e - b * d) / den;
      ca = o + s * zr;
      cb = pn + t * zn;
    }
    Eigen::Vector3d xn;
    if ((cb - ca).norm() > 1e-9) {
      xn = Perpendicular(cb - ca, zn);
    } else {
      xn = Perpendicular(cross.norm() > 1e-12 ? Eigen::Vector3d(cross.normalized()) : x, zn);
    }
    double alpha = SignedAngle(zr, zn, xn);
    if (kAlpha[r] != 0 && alpha * kAlpha[r] < 0) {
      xn = -xn;
      alpha = -alpha;
    }
    DhRow& row = fit.dh[r];
    row.d = (ca - o).dot(zr);
    row.a = (cb - ca).dot(xn);
    row.alpha = alpha;
    row.theta_offset = SignedAngle(x, xn, zr);
    o = cb;
    x = xn;
  }
  // DH frame 6: on axis 6 at the foot of the flange origin, x from the flange x; the rest is dh_tool.
  const Eigen::Vector3d o6 = o + (flange.translation() - o).dot(z[5]) * z[5];
  const Eigen::Vector3d x6 = Perpendicular(flange.linear().col(0), z[5]);
  DhRow& last = fit.dh[5];
  last.d = (o6 - o).dot(z[5]);
  last.a = 0;
  last.alpha = 0;
  last.theta_offset = SignedAngle(x, x6, z[5]);
  const Eigen::Isometry3d frame6 = Frame(o6, x6, z[5]);
  fit.dh_tool = frame6.inverse(Eigen::Isometry) * flange;

  MeasureAgreement(chain, &fit);
  bool ur = true;
  try {
    CheckUrGeometry(fit.dh, field + ".dh");
  } catch (const StatusError&) {
    ur = false;
  }
  if (ur && fit.max_position_error <= kExactTol && fit.max_rotation_error <= kExactTol) {
    fit.kind = IkSolverKind::kUrClosedForm;
    return fit;
  }
  // A calibrated arm: the nominal UR table (alphas exact, the small a's zero), refined by Newton.
  for (int r = 0; r < kDof; ++r) {
    fit.dh[r].alpha = kAlpha[r];
    if (r == 0 || r >= 3) fit.dh[r].a = 0;
  }
  MeasureAgreement(chain, &fit);
  if (fit.max_position_error > kNominalPosTol || fit.max_rotation_error > kNominalRotTol) {
    ThrowInvalidArgument(field, "not a UR-family geometry: the nearest UR DH table misses the chain's "
                                "flange by up to " + Num(fit.max_position_error) + " m / " +
                                Num(fit.max_rotation_error) + " rad (a calibrated UR stays within " +
                                Num(kNominalPosTol) + " m / " + Num(kNominalRotTol) + " rad)");
  }
  try {
    CheckUrGeometry(fit.dh, field + ".dh");
  } catch (const StatusError& e) {
    ThrowInvalidArgument(field, "not a UR-family geometry: " + e.status().field + " " +
                                    e.status().message);
  }
  fit.kind = IkSolverKind::kUrClosedFormRefined;
  return fit;
}

void ConfigureUrIk(RobotModel* robot, const std::string& field) {
  const UrFit fit = FitUrGeometry(robot->chain, field);
  robot->dh = fit.dh;
  robot->dh_base = fit.dh_base;
  robot->dh_tool = fit.dh_tool;
  robot->ik_solver = fit.kind;
}

}  // namespace cellplan::kinematics
