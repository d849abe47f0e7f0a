#pragma once
// Conversion of the wire types into the kinematic model, validating as it goes: every error is a
// StatusError(INVALID_ARGUMENT) naming the field (e.g. "robot.v_max[2]", "workpieces[3].grasp_poses[0]").
#include <string>

#include "cellplan/v1/types.pb.h"
#include "common/kinematics/robot_model.h"

namespace cellplan::kinematics {

// A chain (wire revision 2) validated: 6 joints, rigid origins, unit axes. Names in the message are
// informative (joint names are RobotModel::joint_names).
KinematicChain ChainFromProto(const cellplan::v1::KinematicChain& msg, const std::string& field);
void ChainToProto(const KinematicChain& chain, cellplan::v1::KinematicChain* msg);

// With `chain` set: FK along it, the IK solver from ConfigureUrIk (an unsupported chain is
// INVALID_ARGUMENT naming "<field>.chain"), defaults +-2pi / 180 deg/s unless the message has limits.
// Empty repeated fields keep the preset's defaults; per-joint arrays need 0 or 6 entries; limits
// lower <= upper, |limit| <= 4pi; v_max, a_max > 0; tcp_offset_z >= 0; a custom dh table needs the
// UR geometry (CheckUrGeometry). link_meshes are the collision model's (LinkMeshesFromProto).
RobotModel RobotFromProto(const cellplan::v1::RobotModel& msg, const std::string& field = "robot");

// The rigidity check, the one every pose reader uses: empty when `m` is a rigid transform (finite,
// rotation orthonormal within 1e-6 with det +1, last row 0 0 0 1 within 1e-9), else why not.
std::string RigidTransformError(const Eigen::Matrix4d& m);

// A rigid transform (RigidTransformError): 16 finite numbers, rotation orthonormal within 1e-6 with det +1, last row
// 0 0 0 1. An empty Pose (no numbers) is the identity only when `empty_is_identity`.
Eigen::Isometry3d PoseFromProto(const cellplan::v1::Pose& msg, const std::string& field,
                                bool empty_is_identity = false);
void PoseToProto(const Eigen::Isometry3d& pose, cellplan::v1::Pose* msg);

// Exactly kDof finite numbers.
Joints JointsFromProto(const cellplan::v1::JointConfig& msg, const std::string& field);
void JointsToProto(const Joints& q, cellplan::v1::JointConfig* msg);

}  // namespace cellplan::kinematics
