#include "tests/e2e/mesh_recheck.h"

#include <algorithm>
#include <cmath>

#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/status/status.h"
#include "services/path/lib/query_world.h"
#include "tests/e2e/segment_world.h"

namespace cellplan::e2e {

std::vector<std::string> MeshRecheck(const nlohmann::json& plan, const std::string& cell_path,
                                     const std::map<std::string, std::string>& types,
                                     MeshRecheckStats* stats) {
  return MeshRecheckWithRobot(plan, cell_path, "", types, stats);
}

std::vector<std::string> MeshRecheckWithRobot(const nlohmann::json& plan, const std::string& cell_path,
                                              const std::string& robot_cell_path,
                                              const std::map<std::string, std::string>& types,
                                              MeshRecheckStats* stats) {
  std::vector<std::string> problems;
  MeshRecheckStats local;
  MeshRecheckStats& st = stats ? *stats : local;
  try {
    config::CellFile file = config::LoadCellFile(cell_path);
    if (!robot_cell_path.empty()) {
      const config::CellFile other = config::LoadCellFile(robot_cell_path);
      file.robot = other.robot;
      *file.cell.mutable_allowed_collisions() = other.cell.allowed_collisions();
    }
    for (auto& link : *file.robot.mutable_links()) {
      for (auto& shape : *link.mutable_collision()) shape.clear_spheres();
    }
    file.robot.set_collision_check(v1::COLLISION_CHECK_EXACT);
    file.cell.clear_safety_margin();
    file.cell.set_no_safety_margin(true);
    const auto model = collision::CollisionModelFromProto(file.robot, file.cell);
    const auto type_of = [&](const std::string& id) -> std::string {
      if (auto it = types.find(id); it != types.end()) return it->second;
      if (file.cell.workpiece_types_size() == 1) return file.cell.workpiece_types(0).name();
      return "";
    };
    const auto& segments = plan.at("segments");
    for (size_t s = 0; s < segments.size(); ++s) {
      const auto& seg = segments[s];
      const std::string tag = "segments[" + std::to_string(s) + "] (" + seg.value("kind", "") + " " +
                              seg.value("from", "") + " -> " + seg.value("to", "") + ")";
      std::string holding;
      if (!seg.at("holding").is_null()) {
        holding = type_of(seg.at("holding").get<std::string>());
        if (holding.empty()) {
          problems.push_back(tag + ": type of held '" + seg.at("holding").get<std::string>() + "' unknown");
          continue;
        }
      }
      SegmentCheckAs as;
      std::string why;
      if (!ReadSegmentCheckAs(seg, &as, &why)) {
        if (seg.at("points").size() >= 2) problems.push_back(tag + ": " + why);
        continue;
      }
      // The planner's world of this segment without the other pieces: the fingers at the
      // release width when empty-handed, contact with a support only within the contact zone
      // of the segment's rest pose (issue #15).
      v1::SegmentSpec spec;
      spec.set_kind(as.check_kind);
      if (!holding.empty()) spec.set_holding(holding);
      const path::QueryWorld world(*model, spec, as.a, as.b, tag);
      ++st.segments;
      const auto& pts = seg.at("points");
      kinematics::Joints prev;
      bool reported = false;
      for (size_t k = 0; k < pts.size() && !reported; ++k) {
        const std::vector<double> v = pts[k].at("q").get<std::vector<double>>();
        kinematics::Joints q;
        for (int j = 0; j < kinematics::kDof; ++j) q[j] = v.at(j);
        const int steps = k == 0 ? 1 : std::max(1, static_cast<int>(std::ceil((q - prev).cwiseAbs().maxCoeff() / kMeshRecheckStep)));
        for (int i = k == 0 ? 0 : 1; i <= steps && !reported; ++i) {
          const kinematics::Joints x = k == 0 ? q : kinematics::Joints(prev + (q - prev) * (double(i) / steps));
          ++st.configurations;
          const path::StateCheck r = world.Check(x);
          if (!r.valid) {
            problems.push_back(tag + ": the exact meshes collide (" + r.body_a + " / " + r.body_b + ") near point " +
                               std::to_string(k) + " of " + std::to_string(pts.size()));
            reported = true;  // one problem per segment
          }
        }
        prev = q;
      }
    }
  } catch (const StatusError& e) {
    problems.push_back("mesh recheck: " + e.status().ToString());
  } catch (const std::exception& e) {
    problems.push_back(std::string("mesh recheck: plan.json is malformed: ") + e.what());
  }
  return problems;
}

}  // namespace cellplan::e2e
