#include "gateway/client/view/view_data.h"

#include <memory>

#include "common/collision/cell_model.h"
#include "common/collision/collision_model.h"
#include "common/kinematics/robot_proto.h"
#include "gateway/client/view/cell_json.h"
#include "gateway/client/view/plan_fields.h"
#include "gateway/client/view/plan_segments.h"
#include "gateway/client/view/robot_bodies_json.h"
#include "gateway/client/view/shape_json.h"
#include "gateway/client/view/trajectory_json.h"
#include "gateway/client/view/workpieces_json.h"

namespace cellplan::client::view {
namespace {

using nlohmann::json;
using plan_fields::Bad;

// The plan's robot must be the cell's: the page draws the cell's robot along the plan's joints.
void CheckPlanRobot(const json& plan, const kinematics::RobotModel& robot) {
  constexpr int kDof = kinematics::kDof;
  if (!plan.contains("robot") || !plan["robot"].is_object()) return;
  const json& r = plan["robot"];
  if (r.contains("joint_names") && r["joint_names"].is_array() && r["joint_names"].size() != kDof) {
    Bad("robot.joint_names", "the plan has " + std::to_string(r["joint_names"].size()) +
                                 " joints; the cell's robot has " + std::to_string(kDof));
  }
  if (r.contains("base_pose") && r["base_pose"].is_array() && r["base_pose"].size() == 16) {
    const Eigen::Isometry3d b = plan_fields::Pose16(r["base_pose"], "robot.base_pose");
    if (!b.matrix().isApprox(robot.base.matrix(), 1e-6)) {
      Bad("robot.base_pose", "differs from the cell file's robot base_pose: was the plan made in this cell?");
    }
  }
}

// The robot's name, joints and limits (the charts draw the limits).
json RobotJson(const kinematics::RobotModel& robot) {
  json jr;
  jr["model"] = robot.model;
  jr["joint_names"] = json::array();
  for (const auto& n : robot.joint_names) jr["joint_names"].push_back(n);
  for (const char* key : {"lower", "upper", "v_max", "a_max"}) jr[key] = json::array();
  for (int j = 0; j < kinematics::kDof; ++j) {
    jr["lower"].push_back(robot.lower[j]);
    jr["upper"].push_back(robot.upper[j]);
    jr["v_max"].push_back(robot.v_max[j]);
    jr["a_max"].push_back(robot.a_max[j]);
  }
  return jr;
}

// Plan-level facts for the header.
json PlanFacts(const json& plan) {
  json facts = json::object();
  for (const char* key : {"motion_time_s", "sequence_motion_time_s"}) {
    if (plan.contains(key) && plan[key].is_number()) facts[key] = plan[key];
  }
  if (plan.contains("timing_ms") && plan["timing_ms"].is_object()) facts["timing_ms"] = plan["timing_ms"];
  if (plan.contains("sequencing") && plan["sequencing"].is_object()) facts["sequencing"] = plan["sequencing"];
  return facts;
}

}  // namespace

ViewData BuildViewData(const json& plan, const v1::RobotModel& robot_msg, const v1::CellModel& cell_msg,
                       const v1::Task* task, const ViewOptions& options) {
  if (!plan.is_object()) Bad("plan", "must be a JSON object");
  const kinematics::RobotModel robot = kinematics::RobotFromProto(robot_msg, "robot");
  const collision::CellModel cell = collision::CellFromProto(cell_msg, "cell");
  const auto link_meshes = collision::LinkMeshesFromProto(robot_msg, "robot");
  // The services' own model (one constructor): URDF link geometry, link meshes, gripper, held pieces.
  const std::unique_ptr<collision::CollisionModel> checker =
      collision::CollisionModelFromProto(robot_msg, cell_msg);
  CheckPlanRobot(plan, robot);

  ViewData out;
  json& doc = out.doc;
  doc["format"] = "cellplan.view/1";
  doc["title"] = options.title.empty() ? (cell.name.empty() ? "cellplan" : cell.name) : options.title;
  doc["status"] = plan.contains("status") && plan["status"].is_string() ? plan["status"] : json("OK");
  doc["frames"] = {"base", "shoulder", "upper_arm", "forearm", "wrist1", "wrist2", "wrist3", "flange", "tcp"};
  doc["robot"] = RobotJson(robot);

  // The scene; meshes are embedded once, in this order: robot bodies, obstacles, workpiece types.
  MeshTable meshes(options.max_mesh_triangles);
  doc["bodies"] = RobotBodiesJson(*checker, link_meshes, &meshes);
  doc["has_visual_meshes"] = !link_meshes.empty();
  doc["obstacles"] = ObstaclesJson(cell, &meshes);
  doc["workpiece_types"] = WorkpieceTypesJson(cell, &meshes);

  // The trajectory: the plan's points (charts) and the sampled link poses (3D).
  const std::vector<PlanSegment> segs = ReadSegments(plan, kinematics::kDof);
  AddTrajectory(segs, robot, options, &out);

  doc["workpieces"] = WorkpiecesJson(plan, segs, robot, cell, task);
  doc["meshes"] = meshes.Take();
  doc["plan"] = PlanFacts(plan);
  return out;
}

}  // namespace cellplan::client::view
