#include "tests/e2e/world_recheck.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/kinematics/robot_proto.h"
#include "services/path/lib/query_world.h"
#include "tests/e2e/segment_world.h"

namespace cellplan::e2e {
namespace {

using json = nlohmann::json;

Eigen::Isometry3d Pose(const std::vector<double>& m) {
  Eigen::Matrix4d t;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) t(r, c) = m.at(4 * r + c);
  return Eigen::Isometry3d(t);
}

kinematics::Joints Q(const json& j) {
  const std::vector<double> v = j.get<std::vector<double>>();
  kinematics::Joints q;
  for (int k = 0; k < 6; ++k) q[k] = v.at(k);
  return q;
}

}  // namespace

std::vector<std::string> CheckPlanWorld(const json& plan, const PlanExpectations& expect,
                                        const std::string& cell_file, WorldRecheckModel recheck_model) {
  std::vector<std::string> problems;
  try {
    config::CellFile file = config::LoadCellFile(cell_file);
    if (recheck_model == WorldRecheckModel::kExactMeshes) {
      // The meshes alone decide (no spheres to prefilter), at contact (no margin).
      for (auto& link : *file.robot.mutable_links()) {
        for (auto& shape : *link.mutable_collision()) shape.clear_spheres();
      }
      file.robot.set_collision_check(v1::COLLISION_CHECK_EXACT);
      file.cell.clear_safety_margin();
      file.cell.set_no_safety_margin(true);
    } else {
      // The planner's guarantee: every state it samples (path::DenseCheckOptions, TCP steps of at
      // most 5 mm = the default margin, 0.5 deg) keeps the full safety margin, so a state between
      // two samples keeps at least half of it. The re-check samples other states (the timed
      // points), so it holds them to half the margin: still a clearance, never contact.
      const double margin =
          collision::CollisionModelFromProto(file.robot, file.cell)->cell().safety_margin;
      if (margin > 0) {
        file.cell.set_no_safety_margin(false);
        file.cell.set_safety_margin(margin / 2);
      }
    }
    const auto model = collision::CollisionModelFromProto(file.robot, file.cell);
    const collision::CellModel& cell = model->cell();
    if (cell.workpiece_types.empty()) return {"the cell has no workpiece type"};
    // The demo tasks name no type: the cell's first, as the gateway does.
    const std::string type = cell.workpiece_types[0].name;
    const Eigen::Isometry3d offset = cell.workpiece_types[0].grasp_offset;
    std::map<std::string, Eigen::Isometry3d> lying;  // id -> pose, for every piece not held
    for (const auto& id : expect.workpiece_ids) {
      const auto it = expect.grasp_poses.find(id);
      if (it == expect.grasp_poses.end() || it->second.empty()) {
        return {"no grasp pose known for " + id + ": cannot rebuild the world"};
      }
      lying[id] = Pose(it->second[0]) * offset;
    }
    std::map<std::string, std::pair<Eigen::Isometry3d, Eigen::Isometry3d>> picked;
    for (const auto& p : plan.at("picks")) {
      picked[p.at("workpiece")] = {Pose(p.at("grasp_pose").get<std::vector<double>>()) * offset,
                                   Pose(p.at("putaway_pose").get<std::vector<double>>()) * offset};
    }
    const auto& segments = plan.at("segments");
    const auto kind_at = [&](size_t s) {
      return s < segments.size() ? segments[s].value("kind", std::string("transfer")) : std::string();
    };
    for (size_t s = 0; s < segments.size(); ++s) {
      const json& seg = segments[s];
      const std::string tag = "segments[" + std::to_string(s) + "]";
      const std::string to = seg.at("to"), from = seg.at("from");
      const std::string kind_name = kind_at(s);
      SegmentCheckAs as;
      std::string why;
      if (!ReadSegmentCheckAs(seg, &as, &why)) {
        if (seg.at("points").size() < 2) continue;
        problems.push_back(tag + ": " + why);
        continue;
      }
      const v1::SegmentKind kind = as.kind;
      const bool holding = !seg.at("holding").is_null();
      // A put-back runs the grasp retreat backwards (put_approach at a grasp node) and again.
      const bool at_grasp = to.rfind("grasp:", 0) == 0, at_putaway = to.rfind("putaway:", 0) == 0;
      const bool put_back = as.put_back;
      const std::string piece = to.substr(to.find(':') + 1);
      const std::string held = holding ? piece : std::string();
      // The piece being grasped leaves the world at its grasp_approach, or with the transfer into
      // its grasp when the approach is off (the next segment is then not its approach).
      std::string grasped;
      if (!holding && at_grasp && from != to && kind == v1::SEGMENT_KIND_TRANSFER &&
          kind_at(s + 1) != "grasp_approach")
        grasped = piece;
      if (!holding && at_grasp && kind == v1::SEGMENT_KIND_GRASP_APPROACH) grasped = piece;
      v1::SegmentSpec spec;
      if (holding) spec.set_holding(type);
      for (const auto& [id, pose] : lying) {
        if (id == held || id == grasped) continue;
        v1::PresentWorkpiece* w = spec.add_present();
        w->set_id(id);
        w->set_type(type);
        kinematics::PoseToProto(pose, w->mutable_pose());
      }
      const json& pts = seg.at("points");
      // The way down of a put-back is its grasp retreat reversed: that rest pose and contact.
      spec.set_kind(as.check_kind);
      const path::QueryWorld world(*model, spec, as.a, as.b, tag);
      bool bad = false;
      for (size_t k = 0; k + 1 < pts.size() && !bad; ++k) {
        const kinematics::Joints p = Q(pts[k].at("q")), q = Q(pts[k + 1].at("q"));
        const int n = std::max(1, static_cast<int>(std::ceil((q - p).cwiseAbs().maxCoeff() /
                                                             (0.5 * M_PI / 180))));
        for (int i = 0; i <= n && !bad; ++i) {
          const path::StateCheck c = world.Check(p + (q - p) * (static_cast<double>(i) / n));
          if (!c.valid) {
            problems.push_back(tag + " (" + kind_name + " " + from + " -> " + to +
                               ") collides in its world: " + c.body_a + " touches " + c.body_b +
                               " (between points " + std::to_string(k) + " and " +
                               std::to_string(k + 1) + " of " + std::to_string(pts.size()) + ")");
            bad = true;
          }
        }
      }
      // The world after the segment: the grasped piece gone, a landed one lying.
      if (!grasped.empty()) {
        lying.erase(grasped);
      } else if (put_back && holding) {
        lying[held] = picked.count(held) ? picked[held].first : Pose(expect.grasp_poses.at(held)[0]) * offset;
      } else if (holding && at_putaway &&
                 (kind == v1::SEGMENT_KIND_PUT_APPROACH ||
                  (kind == v1::SEGMENT_KIND_TRANSFER && kind_at(s + 1) != "put_approach"))) {
        if (!picked.count(held)) {
          problems.push_back(tag + " puts down " + held + ", which is not among the picks");
        } else {
          lying[held] = picked[held].second;
        }
      }
    }
  } catch (const std::exception& e) {
    problems.push_back(std::string("world re-check failed: ") + e.what());
  }
  return problems;
}

}  // namespace cellplan::e2e
