#pragma once
// The real UR descriptions committed under deploy/robots, read as a client's cell loader reads them.
#include <string>

#include "cellplan/v1/types.pb.h"
#include "common/config/urdf_robot.h"

namespace cellplan::testing {

inline std::string RobotsDir() { return std::string(CELLPLAN_SOURCE_DIR) + "/deploy/robots"; }

inline config::UrdfRobotSource UrSource(const std::string& model) {
  config::UrdfRobotSource src;
  src.urdf_path = RobotsDir() + "/" + model + ".urdf";
  src.base_link = "base_link";
  src.tip_link = "tool0";
  src.package_paths["ur_description"] = RobotsDir() + "/ur_description";
  return src;
}

// ur5 or ur10 as a v1::RobotModel with chain and links (revision 2).
inline v1::RobotModel LoadUrRobot(const std::string& model) {
  v1::RobotModel msg;
  config::LoadUrdfRobot(UrSource(model), "robot.urdf", &msg);
  return msg;
}

}  // namespace cellplan::testing
