#pragma once
// Checks a plan.json ("cellplan.plan/1") against what any valid plan must satisfy.
#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace cellplan::e2e {

struct PlanExpectations {
  std::vector<std::string> workpiece_ids;  // every id of the task
  std::vector<double> start, end;          // configurations
  std::vector<std::pair<std::string, std::string>> precedence;  // before, after
  // Task poses per id (16 numbers each), when known: each chosen pose must be one of them up to a
  // rotation about its own z axis.
  std::map<std::string, std::vector<std::vector<double>>> grasp_poses, putaway_poses;
  // The cell file the plan was made for: its robot is the FK model (a URDF robot has no preset).
  // Empty: the preset named by the plan's robot.model.
  std::string cell_path;
  // An independent collision model (e.g. deploy/demo/cell_ur5_urdf.yaml: the real UR5 on its exact
  // meshes, not the planner's spheres): every segment is re-checked on it between its points at
  // joint steps <= 0.02 rad. Holding segments use the cell's workpiece type (it must have one).
  std::string recheck_cell_path;
};

// Returns the problems found; empty means the plan is valid.
std::vector<std::string> CheckPlan(const nlohmann::json& plan, const PlanExpectations& expect);

// Reads the thesis's text task format back (for expectations).
PlanExpectations ExpectationsFromTextTask(const std::string& text);

}  // namespace cellplan::e2e
