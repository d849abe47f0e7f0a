#include "common/kinematics/robot_proto.h"

#include <cmath>
#include <sstream>

#include "common/kinematics/ur_geometry.h"
#include "common/status/status.h"

namespace cellplan::kinematics {
namespace {

// Joint limits beyond this would make the 2pi expansion of IK solutions explode; no real arm has
// more than +-2pi (UR: +-363 deg).
constexpr double kMaxAbsLimit = 4 * M_PI;

std::string Idx(const std::string& field, int i) { return field + "[" + std::to_string(i) + "]"; }

std::string Num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

void RequireFinite(double v, const std::string& field) {
  if (!std::isfinite(v)) ThrowInvalidArgument(field, "must be a finite number, got " + Num(v));
}

template <class Repeated>
void RequireCount0or6(const Repeated& r, const std::string& field) {
  if (r.size() != 0 && r.size() != kDof) {
    ThrowInvalidArgument(field, "needs 0 (defaults) or " + std::to_string(kDof) + " entries, got " +
                                    std::to_string(r.size()));
  }
}

}  // namespace

KinematicChain ChainFromProto(const cellplan::v1::KinematicChain& msg, const std::string& field) {
  KinematicChain chain;
  if (msg.joints_size() != kDof) {
    ThrowInvalidArgument(field + ".joints", "needs exactly " + std::to_string(kDof) +
                                                " revolute joints, got " +
                                                std::to_string(msg.joints_size()));
  }
  chain.root = PoseFromProto(msg.root_in_base(), field + ".root_in_base", /*empty_is_identity=*/true);
  chain.tip = PoseFromProto(msg.tip(), field + ".tip", /*empty_is_identity=*/true);
  for (int i = 0; i < kDof; ++i) {
    const auto& j = msg.joints(i);
    const std::string f = Idx(field + ".joints", i);
    chain.joints[i].origin = PoseFromProto(j.origin(), f + ".origin", /*empty_is_identity=*/true);
    if (j.axis_size() != 3) {
      ThrowInvalidArgument(f + ".axis", "needs 3 numbers, got " + std::to_string(j.axis_size()));
    }
    Eigen::Vector3d axis(j.axis(0), j.axis(1), j.axis(2));
    for (int k = 0; k < 3; ++k) RequireFinite(axis[k], f + ".axis[" + std::to_string(k) + "]");
    if (std::abs(axis.norm() - 1) > 1e-6) {
      ThrowInvalidArgument(f + ".axis", "must be a unit vector, length is " + Num(axis.norm()));
    }
    chain.joints[i].axis = axis.normalized();
  }
  return chain;
}

void ChainToProto(const KinematicChain& chain, cellplan::v1::KinematicChain* msg) {
  PoseToProto(chain.root, msg->mutable_root_in_base());
  PoseToProto(chain.tip, msg->mutable_tip());
  msg->clear_joints();
  for (const ChainJoint& j : chain.joints) {
    auto* out = msg->add_joints();
    PoseToProto(j.origin, out->mutable_origin());
    for (int k = 0; k < 3; ++k) out->add_axis(j.axis[k]);
  }
}

RobotModel RobotFromProto(const cellplan::v1::RobotModel& msg, const std::string& field) {
  RobotModel robot;
  if (msg.has_chain()) {
    if (!msg.preset().empty()) {
      ThrowInvalidArgument(field + ".preset", "must be empty when the robot has a chain (URDF)");
    }
    if (msg.dh_size() != 0) {
      ThrowInvalidArgument(field + ".dh", "must be empty when the robot has a chain (URDF)");
    }
    robot = MakeDefaultRobot();
    const std::string& name = msg.chain().robot_name();
    if (name.size() > 128) {
      ThrowInvalidArgument(field + ".chain.robot_name",
                           "is " + std::to_string(name.size()) + " bytes long, at most 128 are allowed");
    }
    robot.model = !name.empty() ? name : msg.chain().root_link().empty() ? "chain" : "urdf";
    robot.chain = ChainFromProto(msg.chain(), field + ".chain");
    ConfigureUrIk(&robot, field + ".chain");
  } else if (!msg.preset().empty()) {
    robot = MakePresetRobot(msg.preset(), field + ".preset");
  } else {
    if (msg.dh_size() == 0) {
      ThrowInvalidArgument(field + ".preset",
                           "is empty and no custom dh table is given: name a preset (ur3, ur3e, ur5, "
                           "ur5e, ur10, ur10e) or give 6 dh rows");
    }
    robot = MakeDefaultRobot();
  }

  const std::string dh_field = field + ".dh";
  if (msg.dh_size() != 0 && msg.dh_size() != kDof) {
    ThrowInvalidArgument(dh_field, "needs 0 (preset) or 6 rows, got " + std::to_string(msg.dh_size()));
  }
  if (msg.dh_size() == kDof) {
    std::array<DhRow, kDof> dh;
    for (int i = 0; i < kDof; ++i) {
      const auto& r = msg.dh(i);
      dh[i] = DhRow{r.d(), r.a(), r.alpha(), r.theta_offset()};
    }
    CheckUrGeometry(dh, dh_field);  // finiteness and the geometry the closed form needs
    SetDhTable(&robot, dh);
    if (msg.preset().empty()) robot.model = "custom";
  }

  const std::string lim_field = field + ".limits";
  RequireCount0or6(msg.limits(), lim_field);
  for (int i = 0; i < msg.limits_size(); ++i) {
    const std::string f = Idx(lim_field, i);
    const double lo = msg.limits(i).lower(), hi = msg.limits(i).upper();
    RequireFinite(lo, f + ".lower");
    RequireFinite(hi, f + ".upper");
    if (lo > hi) {
      ThrowInvalidArgument(f, "lower " + Num(lo) + " is above upper " + Num(hi));
    }
    if (std::abs(lo) > kMaxAbsLimit) ThrowInvalidArgument(f + ".lower", "|" + Num(lo) + "| exceeds 4pi");
    if (std::abs(hi) > kMaxAbsLimit) ThrowInvalidArgument(f + ".upper", "|" + Num(hi) + "| exceeds 4pi");
    robot.lower[i] = lo;
    robot.upper[i] = hi;
  }

  const auto read_positive = [&](const google::protobuf::RepeatedField<double>& values,
                                 const std::string& f, Joints* out) {
    RequireCount0or6(values, f);
    for (int i = 0; i < values.size(); ++i) {
      RequireFinite(values[i], Idx(f, i));
      if (!(values[i] > 0)) ThrowInvalidArgument(Idx(f, i), "must be positive, got " + Num(values[i]));
      (*out)[i] = values[i];
    }
  };
  read_positive(msg.v_max(), field + ".v_max", &robot.v_max);
  read_positive(msg.a_max(), field + ".a_max", &robot.a_max);

  robot.base = PoseFromProto(msg.base_pose(), field + ".base_pose", /*empty_is_identity=*/true);

  RequireFinite(msg.tcp_offset_z(), field + ".tcp_offset_z");
  if (msg.tcp_offset_z() < 0) {
    ThrowInvalidArgument(field + ".tcp_offset_z",
                         "must not be negative (the gripper length along the flange z), got " +
                             Num(msg.tcp_offset_z()));
  }
  robot.tcp_offset_z = msg.tcp_offset_z();

  RequireCount0or6(msg.joint_names(), field + ".joint_names");
  for (int i = 0; i < msg.joint_names_size(); ++i) {
    if (msg.joint_names(i).empty()) ThrowInvalidArgument(Idx(field + ".joint_names", i), "is empty");
    robot.joint_names[i] = msg.joint_names(i);
  }
  return robot;
}

std::string RigidTransformError(const Eigen::Matrix4d& m) {
  if (!m.allFinite()) return "not a rigid transform: a number is NaN or infinite";
  const Eigen::RowVector4d last = m.row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    std::ostringstream os;
    os << "last row must be 0 0 0 1, got " << last;
    return "not a rigid transform: " + os.str();
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double ortho = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho > 1e-6) {
    return "not a rigid transform: rotation is not orthonormal (|R^T R - I| = " + Num(ortho) +
           " > 1e-6)";
  }
  const double det = r.determinant();
  if (det < 0) {
    return "not a rigid transform: rotation is a reflection (det = " + Num(det) + ", must be +1)";
  }
  return "";
}

Eigen::Isometry3d PoseFromProto(const cellplan::v1::Pose& msg, const std::string& field,
                                bool empty_is_identity) {
  if (msg.m_size() == 0 && empty_is_identity) return Eigen::Isometry3d::Identity();
  if (msg.m_size() != 16) {
    ThrowInvalidArgument(field, "a pose needs 16 numbers (4x4 row-major), got " +
                                    std::to_string(msg.m_size()));
  }
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) {
    const double v = msg.m(i);
    if (!std::isfinite(v)) {
      ThrowInvalidArgument(field, "m[" + std::to_string(i) + "] is not finite (" + Num(v) + ")");
    }
    m(i / 4, i % 4) = v;
  }
  const std::string rigid = RigidTransformError(m);
  if (!rigid.empty()) ThrowInvalidArgument(field, rigid);
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  // Snap to the nearest exact rotation so that the rounding we accepted does not propagate.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::Quaterniond(r).normalized().toRotationMatrix();
  pose.translation() = m.topRightCorner<3, 1>();
  return pose;
}

void PoseToProto(const Eigen::Isometry3d& pose, cellplan::v1::Pose* msg) {
  msg->clear_m();
  msg->mutable_m()->Reserve(16);
  const Eigen::Matrix4d& m = pose.matrix();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) msg->add_m(i == 3 ? (j == 3 ? 1.0 : 0.0) : m(i, j));
  }
}

Joints JointsFromProto(const cellplan::v1::JointConfig& msg, const std::string& field) {
  if (msg.q_size() != kDof) {
    ThrowInvalidArgument(field, "needs " + std::to_string(kDof) + " joint angles, got " +
                                    std::to_string(msg.q_size()));
  }
  Joints q;
  for (int i = 0; i < kDof; ++i) {
    RequireFinite(msg.q(i), field + ".q[" + std::to_string(i) + "]");
    q[i] = msg.q(i);
  }
  return q;
}

void JointsToProto(const Joints& q, cellplan::v1::JointConfig* msg) {
  msg->clear_q();
  msg->mutable_q()->Reserve(kDof);  // one allocation, not four (the response holds thousands)
  for (int i = 0; i < kDof; ++i) msg->add_q(q[i]);
}

}  // namespace cellplan::kinematics
