#include "gateway/plan/tray_blockers.h"

#include <algorithm>
#include <map>
#include <set>
#include <string>

#include "gateway/pose_math.h"

namespace cellplan::gateway::plan {

namespace pb = cellplan::v1;

Eigen::Matrix4d TypeGraspOffset(const pb::CellModel& cell, const std::string& type) {
  for (const auto& t : cell.workpiece_types())
    if (t.name() == type && t.has_grasp_offset() && t.grasp_offset().m_size() == 16)
      return posemath::FromProto(t.grasp_offset());
  return Eigen::Matrix4d::Identity();
}

std::vector<pb::PresentWorkpiece> TrayPieces(const pb::Task& task, const std::vector<std::string>& types,
                                             const pb::CellModel& cell) {
  std::vector<pb::PresentWorkpiece> out;
  for (int i = 0; i < task.workpieces_size(); ++i) {
    const auto& w = task.workpieces(i);
    if (w.grasp_poses_size() == 0) continue;
    const Eigen::Matrix4d offset = TypeGraspOffset(cell, types[i]);
    pb::PresentWorkpiece p;
    p.set_id(w.id());
    p.set_type(types[i]);
    posemath::ToProto(posemath::FromProto(w.grasp_poses(0)) * offset, p.mutable_pose());
    out.push_back(std::move(p));
  }
  return out;
}

void ResolveBlockers(const pb::Task& task, IkResult* ik) {
  const int n = task.workpieces_size();
  std::map<std::string, int> index;
  for (int i = 0; i < n; ++i) index[task.workpieces(i).id()] = i;
  bool any = false;
  for (int i = 0; i < n && !any; ++i)
    for (const auto& c : ik->solutions[i].grasp()) any |= c.blocked_by_size() > 0;
  if (!any) return;
  // reached[i]: some order picks i. A blocker that is not a task workpiece never leaves.
  std::vector<uint8_t> reached(n, 0);
  const auto waits_only_for_reached = [&](const pb::IkCandidate& c) {
    for (const std::string& b : c.blocked_by()) {
      const auto it = index.find(b);
      if (it == index.end() || !reached[it->second]) return false;
    }
    return true;
  };
  for (bool grew = true; grew;) {
    grew = false;
    for (int i = 0; i < n; ++i) {
      if (reached[i] || !ik->feasible[i]) continue;
      for (const auto& c : ik->solutions[i].grasp()) {
        if (waits_only_for_reached(c)) {
          reached[i] = 1;
          grew = true;
          break;
        }
      }
    }
  }
  std::map<int, std::string> why(ik->unreachable.begin(), ik->unreachable.end());
  const std::vector<bool> solved = ik->feasible;  // IK's answer; feasible[] changes below
  for (int i = 0; i < n; ++i) {
    if (!solved[i]) continue;
    pb::WorkpieceSolution& sol = ik->solutions[i];
    if (reached[i]) {
      auto* grasps = sol.mutable_grasp();
      grasps->erase(std::remove_if(grasps->begin(), grasps->end(),
                                   [&](const pb::IkCandidate& c) { return !waits_only_for_reached(c); }),
                    grasps->end());
      continue;
    }
    std::set<std::string> blockers;
    for (const auto& c : sol.grasp())
      for (const std::string& b : c.blocked_by()) blockers.insert(b);
    std::string names;
    for (const std::string& b : blockers) {
      const auto it = index.find(b);
      std::string because;
      if (it == index.end()) {
        because = "not a workpiece of the task";
      } else if (!solved[it->second]) {
        because = "never picked: " + ik->solutions[it->second].reason();
      } else if (!reached[it->second]) {
        because = "blocked in turn: a cycle of blockers";
      } else {
        continue;  // picked at some point, but every grasp of i also waits for one that is not
      }
      names += (names.empty() ? "" : "; ") + b + " (" + because + ")";
    }
    why[i] = "every grasp is blocked by a neighbour that never leaves the tray: " + names;
    ik->feasible[i] = false;
  }
  ik->unreachable.assign(why.begin(), why.end());
}

}  // namespace cellplan::gateway::plan
