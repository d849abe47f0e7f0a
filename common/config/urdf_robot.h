#pragma once
// Reads a robot from a URDF (urdfdom) for the client's cell loader: the kinematic chain from
// base_link to tip_link, joint limits and names, and every link's <collision> geometry with its
// mesh files read (assimp) and embedded as bytes. Only this loader opens files; the wire carries what
// it read (v1::RobotModel.chain and .links, revision 2).
#include <map>
#include <string>
#include <vector>

#include "cellplan/v1/types.pb.h"

namespace cellplan::config {

struct UrdfRobotSource {
  std::string urdf_path;   // the URDF file
  std::string base_link;   // chain root (ROS UR: base_link)
  std::string tip_link;    // flange (ROS UR: tool0)
  // Link whose frame is the UR controller's base frame, joined to base_link by fixed joints. Empty:
  // the link "base" if it is such a link (ROS-Industrial convention), else base_link itself.
  std::string controller_frame;
  std::map<std::string, std::string> package_paths;  // package:// name -> folder
};

// Fills robot->chain, ->links, ->limits, ->v_max and ->joint_names (overwriting them). Throws
// StatusError(INVALID_ARGUMENT, field) whose message names the URDF element at fault: an unreadable
// or invalid file, a cycle or a link with two parents, a chain that is not six revolute joints
// (naming the joint), a mesh that is missing or unreadable, an unknown package:// name (naming the
// link and the URI).
void LoadUrdfRobot(const UrdfRobotSource& source, const std::string& field,
                   cellplan::v1::RobotModel* robot);

// Adds command-line `NAME=FOLDER` items (the tools' --package) to source->package_paths. Throws
// StatusError(INVALID_ARGUMENT, field) for an item without '='.
void AddPackagePaths(const std::vector<std::string>& items, const std::string& field,
                     UrdfRobotSource* source);

}  // namespace cellplan::config
