#pragma once
// A linear segment (SegmentSpec.kind != TRANSFER, issue #15): the TCP on the straight line from
// FK(start) to FK(goal), the orientation interpolated, traced on start's IK branch
// (kinematics::TraceLine: TCP within 1 mm of the line, no joint jump) which must arrive at `goal`;
// every traced configuration and joint interpolations between them (at most 0.5 deg apart) are
// collision-checked; the line is timed rest to rest by a trapezoid along it within the joint
// velocity and acceleration limits and the TCP speed limit, sampled every 8 ms.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "common/kinematics/robot_model.h"
#include "services/path/lib/segment_planner.h"

namespace cellplan::path {

inline constexpr double kDefaultLinearSpeed = 0.25;  // m/s
inline constexpr double kMaxLinearSpeed = 2.0;       // m/s

struct LinearRequest {
  Joints start = Joints::Zero();
  Joints goal = Joints::Zero();
  double speed = kDefaultLinearSpeed;  // TCP, m/s (> 0)
  double sample_period = 0.008;        // s
  std::string field = "segment";       // prefix of error fields
};

// The TCP path of a linear result is in `tcp_path` (one pose per trajectory point). Outcomes:
// kPlanned; kStartOrGoalInvalid (an end in collision); kDisconnected (the line collides, leaves
// the joint limits or cannot be followed: more budget would not help). Throws
// StatusError(INVALID_ARGUMENT) naming the field for ends outside the limits or not finite, and
// "<field>.goal" when the line followed from start on its branch does not end at goal.
SegmentResult PlanLinearSegment(const kinematics::RobotModel& robot, const PlanningSpace& space,
                                const LinearRequest& request);

}  // namespace cellplan::path
