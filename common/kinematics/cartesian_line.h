#pragma once
// A straight-line TCP move traced in joint space on one IK branch (issue #15: approach and
// retreat). The joint path follows the line by damped Newton steps from the previous
// configuration, so it stays on the branch it starts on; a step that does not converge, jumps, or
// leaves the joint limits makes the line infeasible. The IK service checks candidates' approach and
// retreat with it, the path service plans linear segments with it: one definition of "the line".
#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <vector>

#include "common/kinematics/robot_model.h"

namespace cellplan::kinematics {

struct LineOptions {
  double step = 0.002;           // m of TCP travel between traced configurations
  double max_deviation = 0.001;  // m: TCP distance from the line, at samples and midpoints
  // rad on any joint per step: more is a jump (a branch flip near a singularity); at 2 mm per
  // step this is 25 rad per metre of TCP travel.
  double max_joint_step = 0.05;
  double max_rotation_deviation = 1e-3;  // rad from the interpolated orientation, at samples
  bool check_limits = true;  // false: the caller checks the joint limits (e.g. per 2pi variant)
};

struct LineTrace {
  bool ok = false;
  std::string reason;      // when not ok: what failed and where along the line (in %)
  std::vector<Joints> q;   // the joint path, from q0 to the line's end (both included)
  std::vector<double> s;   // TCP distance travelled at each q, m (the last is the line's length)
  double max_deviation = 0;  // m, largest TCP distance from the line found
};

// The TCP from its pose at q0 to `target` (cell frame): position on the straight line,
// orientation interpolated (slerp).
LineTrace TraceLine(const RobotModel& robot, const Joints& q0, const Eigen::Isometry3d& target,
                    const LineOptions& options = {});

// The pose `distance` m from the TCP at q along `direction` (cell frame, normalised here).
Eigen::Isometry3d Displaced(const RobotModel& robot, const Joints& q,
                            const Eigen::Vector3d& direction, double distance);

// Visits the configurations a dense check of the traced path needs: every traced one, plus joint
// interpolations between neighbours so that no joint moves more than `max_joint_step` between two
// visited ones. Stops at the first for which `visit` returns false and returns false.
bool VisitDense(const LineTrace& trace, double max_joint_step,
                const std::function<bool(const Joints&)>& visit);

}  // namespace cellplan::kinematics
