#include "common/kinematics/robot_model.h"

#include <cmath>

#include "common/status/status.h"

namespace cellplan::kinematics {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct PresetData {
  const char* name;
  double d1, a2, a3, d4, d5, d6;  // Universal Robots' published DH parameters
  // Published maximum joint speeds (deg/s), base first.
  std::array<double, kDof> v_max_deg;
  // Approximate outer radii (m) of the links (base, shoulder, upper arm, forearm, wrist 1..3),
  // read off the published datasheet drawings; the collision model pads them with its margin.
  std::array<double, kDof + 1> radius;
};

// Speeds: UR3/UR3e datasheets: base, shoulder, elbow 180 deg/s, wrists 360 deg/s. UR5/UR5e: 180 deg/s
// all joints. UR10/UR10e: base and shoulder 120 deg/s, elbow and wrists 180 deg/s.
constexpr PresetData kPresets[] = {
    {"ur3", 0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819,
     {180, 180, 180, 360, 360, 360}, {0.064, 0.060, 0.045, 0.040, 0.035, 0.035, 0.032}},
    {"ur3e", 0.15185, -0.24355, -0.2132, 0.13105, 0.08535, 0.0921,
     {180, 180, 180, 360, 360, 360}, {0.064, 0.060, 0.045, 0.040, 0.035, 0.035, 0.032}},
    {"ur5", 0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823,
     {180, 180, 180, 180, 180, 180}, {0.076, 0.075, 0.060, 0.050, 0.045, 0.045, 0.040}},
    {"ur5e", 0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996,
     {180, 180, 180, 180, 180, 180}, {0.076, 0.075, 0.060, 0.050, 0.045, 0.045, 0.040}},
    {"ur10", 0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922,
     {120, 120, 180, 180, 180, 180}, {0.095, 0.090, 0.075, 0.060, 0.050, 0.050, 0.045}},
    {"ur10e", 0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655,
     {120, 120, 180, 180, 180, 180}, {0.095, 0.090, 0.075, 0.060, 0.050, 0.050, 0.045}},
};

}  // namespace

std::array<DhRow, kDof> UrDhTable(double d1, double a2, double a3, double d4, double d5,
                                  double d6) {
  return {{{d1, 0, M_PI / 2, 0},
           {0, a2, 0, 0},
           {0, a3, 0, 0},
           {d4, 0, M_PI / 2, 0},
           {d5, 0, -M_PI / 2, 0},
           {d6, 0, 0, 0}}};
}

KinematicChain ChainFromDh(const std::array<DhRow, kDof>& dh) {
  // DH: prod_i Rz(q_i) M_i with M_i = Rz(theta_offset) Tz(d) Tx(a) Rx(alpha). A chain puts the
  // motion last: prod_i (O_i Rz(q_i)) * tip, so O_1 = I, O_{i+1} = M_i, tip = M_6.
  const auto fixed = [](const DhRow& r) {
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.rotate(Eigen::AngleAxisd(r.theta_offset, Eigen::Vector3d::UnitZ()));
    m.translate(Eigen::Vector3d(0, 0, r.d));
    m.translate(Eigen::Vector3d(r.a, 0, 0));
    m.rotate(Eigen::AngleAxisd(r.alpha, Eigen::Vector3d::UnitX()));
    return m;
  };
  KinematicChain chain;
  for (int i = 0; i < kDof; ++i) {
    chain.joints[i].origin = i == 0 ? Eigen::Isometry3d::Identity() : fixed(dh[i - 1]);
    chain.joints[i].axis = Eigen::Vector3d::UnitZ();
  }
  chain.tip = fixed(dh[kDof - 1]);
  return chain;
}

void SetDhTable(RobotModel* robot, const std::array<DhRow, kDof>& dh) {
  robot->dh = dh;
  robot->chain = ChainFromDh(dh);
  robot->dh_base = robot->dh_tool = Eigen::Isometry3d::Identity();
  robot->ik_solver = IkSolverKind::kUrClosedForm;
}

RobotModel MakeDefaultRobot() {
  RobotModel robot;
  robot.model = "custom";
  robot.lower = Joints::Constant(-2 * M_PI);
  robot.upper = Joints::Constant(2 * M_PI);
  robot.lower[2] = -M_PI;  // the elbow cannot pass through the upper arm
  robot.upper[2] = M_PI;
  robot.v_max = Joints::Constant(M_PI);
  robot.a_max = Joints::Constant(kDefaultAccelerationLimit);
  robot.joint_names = {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                       "wrist_1_joint",      "wrist_2_joint",       "wrist_3_joint"};
  robot.link_radius = {0.076, 0.075, 0.060, 0.050, 0.045, 0.045, 0.040};
  return robot;
}

RobotModel MakePresetRobot(std::string_view preset, std::string_view field) {
  for (const PresetData& p : kPresets) {
    if (preset != p.name) continue;
    RobotModel robot = MakeDefaultRobot();
    robot.model = p.name;
    SetDhTable(&robot, UrDhTable(p.d1, p.a2, p.a3, p.d4, p.d5, p.d6));
    for (int i = 0; i < kDof; ++i) robot.v_max[i] = p.v_max_deg[i] * kDeg;
    robot.link_radius = p.radius;
    return robot;
  }
  std::string known;
  for (const std::string& n : PresetNames()) known += (known.empty() ? "" : ", ") + n;
  ThrowInvalidArgument(std::string(field),
                       "unknown robot preset '" + std::string(preset) + "' (known: " + known + ")");
}

void CheckUrGeometry(const std::array<DhRow, kDof>& dh, const std::string& field) {
  constexpr double kTol = 1e-9;
  static constexpr double kAlpha[kDof] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
  for (int i = 0; i < kDof; ++i) {
    const std::string row = field + "[" + std::to_string(i) + "]";
    const DhRow& r = dh[i];
    if (!std::isfinite(r.d)) ThrowInvalidArgument(row + ".d", "must be finite");
    if (!std::isfinite(r.a)) ThrowInvalidArgument(row + ".a", "must be finite");
    if (!std::isfinite(r.alpha)) ThrowInvalidArgument(row + ".alpha", "must be finite");
    if (!std::isfinite(r.theta_offset)) ThrowInvalidArgument(row + ".theta_offset", "must be finite");
    if (std::abs(r.alpha - kAlpha[i]) > kTol) {
      ThrowInvalidArgument(row + ".alpha",
                           "is " + std::to_string(r.alpha) + " but the UR geometry needs " +
                               std::to_string(kAlpha[i]) + " (alpha = pi/2, 0, 0, pi/2, -pi/2, 0)");
    }
    const bool a_must_be_zero = (i == 0 || i >= 3);
    if (a_must_be_zero && std::abs(r.a) > kTol) {
      ThrowInvalidArgument(row + ".a", "must be 0 for the UR geometry (only a2 and a3 are links)");
    }
    if (!a_must_be_zero && std::abs(r.a) <= kTol) {
      ThrowInvalidArgument(row + ".a", "must be non-zero (upper arm / forearm length)");
    }
  }
}

const std::vector<std::string>& PresetNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const PresetData& p : kPresets) out.emplace_back(p.name);
    return out;
  }();
  return names;
}

}  // namespace cellplan::kinematics
