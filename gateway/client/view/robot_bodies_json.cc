#include "gateway/client/view/robot_bodies_json.h"

#include <map>
#include <string>

namespace cellplan::client::view {

using nlohmann::json;
using collision::Shape;

json RobotBodiesJson(const collision::CollisionModel& checker,
                     const std::vector<collision::LinkMesh>& link_meshes, MeshTable* meshes) {
  json bodies = json::array();
  std::map<int, const collision::LinkMesh*> mesh_of_link;
  for (const auto& lm : link_meshes) mesh_of_link[lm.link] = &lm;
  for (const auto& b : checker.RobotBodies()) {
    json jb;
    jb["name"] = b.name;
    jb["frame"] = b.frame;
    const bool held = b.name.rfind("held:", 0) == 0;
    const bool gripper = b.name.rfind("gripper.", 0) == 0;
    jb["group"] = held ? "held" : gripper ? "gripper" : "arm";
    if (held) jb["type"] = b.name.substr(5);
    jb["collision"] = json::array({ShapeJson(b.shape, b.local_open, meshes, "robot body " + b.name)});
    if (!b.local_closed.isApprox(b.local_open)) jb["closed_pose"] = PoseJson(b.local_closed);
    const int link = (!held && !gripper) ? b.frame : -1;
    if (link >= 0 && mesh_of_link.count(link)) {
      const collision::LinkMesh& lm = *mesh_of_link[link];
      Shape s;
      s.kind = Shape::Kind::kMesh;
      if (b.shape.kind == Shape::Kind::kMesh) {
        jb["visual"] = jb["collision"];  // the checker uses this very mesh: embedded once
      } else {
        s.mesh = lm.mesh;
        jb["visual"] = json::array({ShapeJson(s, lm.offset, meshes, "robot.link_meshes link " + std::to_string(link))});
      }
    }
    bodies.push_back(std::move(jb));
  }
  return bodies;
}

}  // namespace cellplan::client::view
