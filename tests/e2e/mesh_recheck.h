#pragma once
// Re-checks a plan.json densely against the exact collision geometry of the cell's robot: every
// segment, between every two consecutive points, at most kMeshRecheckStep rad apart in each joint,
// the robot's link meshes without their covering spheres (FCL mesh-mesh, exact BVH for
// primitive-mesh), gripper and held piece as in the cell, the cell's static obstacles and allowed
// pairs, no safety margin (a real contact). Independent of the planner's checker (the spheres).
// For a preset robot the capsules are the robot's geometry. Present workpieces and the world are
// tests/e2e/world_recheck's business.
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace cellplan::e2e {

inline constexpr double kMeshRecheckStep = 0.005;  // rad per joint between checked configurations

struct MeshRecheckStats {
  int segments = 0;
  long configurations = 0;  // checked
};

// `types`: workpiece id -> type, for what a segment holds; empty: the cell's only workpiece type.
// Returns the problems found (segment, point, the bodies in contact); empty means free.
std::vector<std::string> MeshRecheck(const nlohmann::json& plan, const std::string& cell_path,
                                     const std::map<std::string, std::string>& types = {},
                                     MeshRecheckStats* stats = nullptr);

// The same with another robot: the robot (and the allowed pairs, which name its bodies) of
// `robot_cell_path`, the gripper, workpieces and obstacles of `cell_path`. For "would this plan of
// the capsule model be free on the real UR5's meshes" (the two cells share the obstacles' names).
std::vector<std::string> MeshRecheckWithRobot(const nlohmann::json& plan, const std::string& cell_path,
                                              const std::string& robot_cell_path,
                                              const std::map<std::string, std::string>& types = {},
                                              MeshRecheckStats* stats = nullptr);

}  // namespace cellplan::e2e
