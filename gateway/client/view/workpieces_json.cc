#include "gateway/client/view/workpieces_json.h"

#include <map>
#include <string>

#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "gateway/client/view/plan_fields.h"
#include "gateway/client/view/shape_json.h"

namespace cellplan::client::view {

using nlohmann::json;
using namespace plan_fields;

json WorkpiecesJson(const json& plan, const std::vector<PlanSegment>& segs,
                    const kinematics::RobotModel& robot, const collision::CellModel& cell,
                    const v1::Task* task) {
  std::map<std::string, const collision::WorkpieceType*> type_of;
  for (const auto& t : cell.workpiece_types) type_of[t.name] = &t;
  const std::string default_type = cell.workpiece_types.empty() ? "" : cell.workpiece_types[0].name;
  std::map<std::string, const v1::TaskWorkpiece*> task_wp;
  if (task) {
    for (const auto& w : task->workpieces()) task_wp[w.id()] = &w;
  }
  auto type_for = [&](const std::string& id) -> std::string {
    auto it = task_wp.find(id);
    if (it != task_wp.end() && !it->second->type().empty()) return it->second->type();
    return default_type;
  };
  auto offset_for = [&](const std::string& type) -> Eigen::Isometry3d {
    auto it = type_of.find(type);
    return it == type_of.end() ? Eigen::Isometry3d::Identity() : it->second->grasp_offset;
  };
  json wps = json::array();
  std::map<std::string, bool> listed;
  const json picks = plan.contains("picks") && plan["picks"].is_array() ? plan["picks"] : json::array();
  for (size_t i = 0; i < picks.size(); ++i) {
    const std::string f = "picks[" + std::to_string(i) + "]";
    const std::string id = String(picks[i], "workpiece", f);
    const std::string type = type_for(id);
    const Eigen::Isometry3d offset = offset_for(type);
    const Eigen::Isometry3d at_pick = Pose16(Member(picks[i], "grasp_pose", f), f + ".grasp_pose") * offset;
    const Eigen::Isometry3d at_place = Pose16(Member(picks[i], "putaway_pose", f), f + ".putaway_pose") * offset;
    json events = json::array();
    bool held = false;
    for (size_t k = 0; k < segs.size(); ++k) {
      const bool holds = segs[k].holding == id;
      if (holds && !held) {
        // Gripped when the arm arrived (the dwell before this segment is the gripper closing).
        const double t = k > 0 ? segs[k - 1].points.back().t() : segs[k].points.front().t();
        events.push_back({{"t", t}, {"held", true}});
      } else if (!holds && held) {
        const Eigen::Isometry3d tcp = kinematics::LinkFrames(robot, PointJoints(segs[k - 1].points.back()))[kinematics::kTcpFrame];
        events.push_back({{"t", segs[k - 1].points.back().t()}, {"held", false}, {"pose", PoseJson(tcp * offset)}});
      }
      held = holds;
    }
    if (held) {
      const Eigen::Isometry3d tcp = kinematics::LinkFrames(robot, PointJoints(segs.back().points.back()))[kinematics::kTcpFrame];
      events.push_back({{"t", segs.back().points.back().t()}, {"held", false}, {"pose", PoseJson(tcp * offset)}});
    }
    wps.push_back({{"id", id},
                   {"type", type},
                   {"reachable", true},
                   {"pose", PoseJson(at_pick)},
                   {"target_pose", PoseJson(at_place)},
                   {"events", std::move(events)}});
    listed[id] = true;
  }
  const json unreachable = plan.contains("unreachable") && plan["unreachable"].is_array() ? plan["unreachable"] : json::array();
  for (size_t i = 0; i < unreachable.size(); ++i) {
    const std::string f = "unreachable[" + std::to_string(i) + "]";
    const std::string id = String(unreachable[i], "workpiece", f);
    const std::string reason = unreachable[i].contains("reason") && unreachable[i]["reason"].is_string()
                                   ? unreachable[i]["reason"].get<std::string>() : "";
    const std::string type = type_for(id);
    json w = {{"id", id}, {"type", type}, {"reachable", false}, {"reason", reason}, {"events", json::array()}};
    auto it = task_wp.find(id);
    if (it != task_wp.end() && it->second->grasp_poses_size() > 0) {
      w["pose"] = PoseJson(kinematics::PoseFromProto(it->second->grasp_poses(0), "task.workpieces." + id) *
                           offset_for(type));
    }
    wps.push_back(std::move(w));
    listed[id] = true;
  }
  // A task workpiece the plan neither picks nor reports: shown, never silently dropped.
  if (task) {
    for (const auto& w : task->workpieces()) {
      if (listed.count(w.id())) continue;
      json j = {{"id", w.id()}, {"type", type_for(w.id())}, {"reachable", false},
                {"reason", "not in the plan (neither picked nor reported unreachable)"},
                {"events", json::array()}};
      if (w.grasp_poses_size() > 0) {
        j["pose"] = PoseJson(kinematics::PoseFromProto(w.grasp_poses(0), "task.workpieces." + w.id()) *
                             offset_for(type_for(w.id())));
      }
      wps.push_back(std::move(j));
    }
  }
  return wps;
}

}  // namespace cellplan::client::view
