#pragma once
// Checks a plan.json ("cellplan.plan/2") against what any valid plan must satisfy.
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
  // When set (the cell file the plan was made for): every segment is also re-checked against the
  // full world of its moment (world_recheck.h); needs grasp_poses of every workpiece.
  std::string cell_file;
  // The cell file whose robot made the plan, for the FK checks when cell_file is not set (a URDF
  // robot such as the demo cell's real UR5 has no preset the plan could name). Neither set: the
  // plan's robot.model preset.
  std::string robot_cell_file;
};

// Returns the problems found; empty means the plan is valid.
std::vector<std::string> CheckPlan(const nlohmann::json& plan, const PlanExpectations& expect);

// Reads the thesis's text task format back (for expectations).
PlanExpectations ExpectationsFromTextTask(const std::string& text);

// Reads a YAML task (start, end, workpieces' grasp and put-down poses, precedence) for a plan made
// in `cell_file`, which is set as the expectations' cell (FK on its robot, every segment's world).
PlanExpectations ExpectationsFromYamlTask(const std::string& text, const std::string& cell_file);

}  // namespace cellplan::e2e
