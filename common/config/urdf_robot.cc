#include "common/config/urdf_robot.h"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <set>
#include <tuple>

#include "common/collision/cell_model.h"
#include "common/kinematics/robot_proto.h"
#include "common/status/status.h"

namespace cellplan::config {
namespace {

namespace fs = std::filesystem;

// urdfdom reports through console_bridge; keep its last error for our message, print nothing.
class CaptureErrors : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && last_.empty()) last_ = text;
  }
  std::string last_;
};

std::string ReadFile(const fs::path& p, const std::string& field, const std::string& what) {
  std::ifstream in(p, std::ios::binary);
  if (!in) ThrowInvalidArgument(field, what + ": cannot read '" + p.string() + "': " + std::strerror(errno));
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) ThrowInvalidArgument(field, what + ": '" + p.string() + "' is empty");
  return bytes;
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

const char* JointTypeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
  }
  return "unknown";
}

// The tree check urdfdom does not explain: every link has at most one parent, and following parents
// never comes back (a cycle leaves no root, which urdfdom only reports as "no root link").
void CheckTree(const std::string& xml, const std::string& field, const std::string& where) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    ThrowInvalidArgument(field, where + ":" + std::to_string(doc.ErrorRow()) +
                                    ": not valid XML: " + doc.ErrorDesc());
  }
  const TiXmlElement* robot = doc.RootElement();
  if (!robot || std::string(robot->Value()) != "robot") {
    ThrowInvalidArgument(field, where + ": the root element is not <robot>");
  }
  std::map<std::string, std::pair<std::string, std::string>> parent_of;  // child -> (parent, joint)
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const char* name = j->Attribute("name");
    const TiXmlElement* parent = j->FirstChildElement("parent");
    const TiXmlElement* child = j->FirstChildElement("child");
    const std::string jn = name ? name : "?";
    const std::string line = where + ":" + std::to_string(j->Row());
    if (!parent || !parent->Attribute("link") || !child || !child->Attribute("link")) {
      ThrowInvalidArgument(field, line + ": joint '" + jn + "' needs <parent link=..> and <child link=..>");
    }
    const std::string c = child->Attribute("link");
    auto [it, inserted] = parent_of.emplace(c, std::make_pair(std::string(parent->Attribute("link")), jn));
    if (!inserted) {
      ThrowInvalidArgument(field, line + ": joint '" + jn + "': link '" + c +
                                      "' already has a parent (joint '" + it->second.second +
                                      "'): a URDF is a tree");
    }
  }
  for (const auto& [start, unused] : parent_of) {
    std::vector<std::string> links{start}, joints;
    while (true) {
      auto it = parent_of.find(links.back());
      if (it == parent_of.end()) break;
      joints.push_back(it->second.second);
      const std::string next = it->second.first;
      const auto again = std::find(links.begin(), links.end(), next);
      if (again != links.end()) {
        // The cycle: the joints from the first visit of `next` on.
        std::string cycle;
        for (size_t k = static_cast<size_t>(again - links.begin()); k < joints.size(); ++k) {
          cycle += (cycle.empty() ? "" : ", ") + ("'" + joints[k] + "'");
        }
        ThrowInvalidArgument(field, where + ": the joints " + cycle + " form a cycle through link '" +
                                        next + "': a URDF is a tree");
      }
      links.push_back(next);
    }
  }
}

struct Resolved {
  fs::path path;
  std::string ext;
};

// package://pkg/rest via the package_paths map, file:///abs, or a path relative to the URDF.
Resolved ResolveUri(const std::string& uri, const UrdfRobotSource& source, const fs::path& urdf_dir,
                    const std::string& field, const std::string& what) {
  Resolved r;
  const std::string pkg_prefix = "package://", file_prefix = "file://";
  if (uri.rfind(pkg_prefix, 0) == 0) {
    const std::string rest = uri.substr(pkg_prefix.size());
    const size_t slash = rest.find('/');
    const std::string pkg = rest.substr(0, slash);
    auto it = source.package_paths.find(pkg);
    if (it == source.package_paths.end()) {
      std::string known;
      for (const auto& [k, v] : source.package_paths) known += (known.empty() ? "" : ", ") + k;
      ThrowInvalidArgument(field, what + ": unknown package '" + pkg + "' in '" + uri +
                                      "' (robot.package_paths has: " +
                                      (known.empty() ? "none" : known) + ")");
    }
    r.path = fs::path(it->second) / (slash == std::string::npos ? "" : rest.substr(slash + 1));
  } else if (uri.rfind(file_prefix, 0) == 0) {
    r.path = uri.substr(file_prefix.size());
  } else {
    r.path = fs::path(uri);
    if (r.path.is_relative()) r.path = urdf_dir / r.path;
  }
  r.ext = r.path.extension().string();
  if (!r.ext.empty()) r.ext = r.ext.substr(1);
  for (char& c : r.ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

}  // namespace

void LoadUrdfRobot(const UrdfRobotSource& source, const std::string& field, v1::RobotModel* robot) {
  const fs::path urdf_path(source.urdf_path);
  const std::string where = urdf_path.string();
  const std::string xml = ReadFile(urdf_path, field, "URDF");
  CheckTree(xml, field, where);

  urdf::ModelInterfaceSharedPtr model;
  {
    static std::mutex mu;  // console_bridge's handler is process-wide
    std::lock_guard lock(mu);
    CaptureErrors capture;
    console_bridge::useOutputHandler(&capture);
    model = urdf::parseURDF(xml);
    console_bridge::restorePreviousOutputHandler();
    if (!model) {
      ThrowInvalidArgument(field, where + ": not a valid URDF: " +
                                      (capture.last_.empty() ? "urdfdom refused it" : capture.last_));
    }
  }
  const auto link_of = [&](const std::string& name, const std::string& key) {
    urdf::LinkConstSharedPtr l = model->getLink(name);
    if (!l) ThrowInvalidArgument(field + "." + key, where + ": no link '" + name + "' in the URDF");
    return l;
  };
  const urdf::LinkConstSharedPtr base = link_of(source.base_link, "base_link");
  const urdf::LinkConstSharedPtr tip = link_of(source.tip_link, "tip_link");

  // The chain: from the tip up to the base, then reversed.
  std::vector<urdf::JointConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr l = tip; l != base;) {
    if (!l->parent_joint) {
      ThrowInvalidArgument(field + ".tip_link", where + ": link '" + source.tip_link +
                                                     "' is not below base_link '" + source.base_link + "'");
    }
    path.push_back(l->parent_joint);
    l = model->getLink(l->parent_joint->parent_link_name);
  }
  std::reverse(path.begin(), path.end());
  kinematics::KinematicChain chain;
  std::map<std::string, int> frame_of_link{{base->name, 0}};
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();  // fixed joints since the last frame
  std::vector<urdf::JointConstSharedPtr> movable;
  for (const auto& j : path) {
    if (j->type == urdf::Joint::FIXED) {
      pending = pending * ToIsometry(j->parent_to_joint_origin_transform);
      continue;
    }
    if (j->type != urdf::Joint::REVOLUTE && j->type != urdf::Joint::CONTINUOUS) {
      ThrowInvalidArgument(field, where + ": joint '" + j->name + "' is " + JointTypeName(j->type) +
                                      ": the chain from '" + source.base_link + "' to '" +
                                      source.tip_link + "' may hold only revolute (and fixed) joints");
    }
    if (movable.size() == kinematics::kDof) {
      ThrowInvalidArgument(field, where + ": joint '" + j->name + "' is a 7th movable joint between '" +
                                      source.base_link + "' and '" + source.tip_link +
                                      "' (six are supported)");
    }
    kinematics::ChainJoint& cj = chain.joints[movable.size()];
    cj.origin = pending * ToIsometry(j->parent_to_joint_origin_transform);
    cj.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
    if (!(cj.axis.norm() > 1e-9)) {
      ThrowInvalidArgument(field, where + ": joint '" + j->name + "' has a zero axis");
    }
    cj.axis.normalize();
    pending = Eigen::Isometry3d::Identity();
    movable.push_back(j);
    frame_of_link[j->child_link_name] = static_cast<int>(movable.size());
  }
  if (movable.size() != kinematics::kDof) {
    ThrowInvalidArgument(field, where + ": the chain from '" + source.base_link + "' to '" +
                                    source.tip_link + "' has " + std::to_string(movable.size()) +
                                    " movable joints (six are supported)");
  }
  chain.tip = pending;

  // Every link's frame: walk up through fixed joints to base_link or a chain joint's child.
  const auto locate = [&](urdf::LinkConstSharedPtr l, Eigen::Isometry3d* in_frame) -> int {
    *in_frame = Eigen::Isometry3d::Identity();
    while (true) {
      auto it = frame_of_link.find(l->name);
      if (it != frame_of_link.end()) return it->second;
      if (!l->parent_joint) return -1;  // above base_link or in another tree branch
      if (l->parent_joint->type != urdf::Joint::FIXED) return -2;  // on a joint outside the chain
      *in_frame = ToIsometry(l->parent_joint->parent_to_joint_origin_transform) * *in_frame;
      l = model->getLink(l->parent_joint->parent_link_name);
    }
  };

  // The controller's base frame (joined to base_link by fixed joints).
  std::string controller = source.controller_frame;
  if (controller.empty()) {
    Eigen::Isometry3d unused;
    const urdf::LinkConstSharedPtr b = model->getLink("base");
    controller = (b && locate(b, &unused) == 0) ? "base" : source.base_link;
  }
  {
    Eigen::Isometry3d controller_in_root;
    if (locate(link_of(controller, "controller_frame"), &controller_in_root) != 0) {
      ThrowInvalidArgument(field + ".controller_frame",
                           where + ": link '" + controller + "' is not fixed to base_link '" +
                               source.base_link + "'");
    }
    chain.root = controller_in_root.inverse(Eigen::Isometry);
  }

  robot->clear_preset();
  robot->clear_dh();
  robot->clear_link_meshes();
  v1::KinematicChain* wire_chain = robot->mutable_chain();
  kinematics::ChainToProto(chain, wire_chain);
  wire_chain->set_root_link(source.base_link);
  wire_chain->set_tip_link(source.tip_link);
  if (model->getName().size() > 128) {
    ThrowInvalidArgument(field, where + ": <robot name> is " + std::to_string(model->getName().size()) +
                                    " bytes long, at most 128 are allowed");
  }
  wire_chain->set_robot_name(model->getName());
  robot->clear_limits();
  robot->clear_v_max();
  robot->clear_joint_names();
  for (int i = 0; i < kinematics::kDof; ++i) {
    const auto& j = movable[i];
    wire_chain->mutable_joints(i)->set_name(j->name);
    robot->add_joint_names(j->name);
    v1::JointLimit* lim = robot->add_limits();
    if (j->type == urdf::Joint::CONTINUOUS || !j->limits) {
      lim->set_lower(-2 * M_PI);
      lim->set_upper(2 * M_PI);
    } else {
      lim->set_lower(j->limits->lower);
      lim->set_upper(j->limits->upper);
    }
    if (j->limits && j->limits->velocity > 0) {
      robot->add_v_max(j->limits->velocity);
    } else {
      robot->add_v_max(M_PI);  // the UR default (180 deg/s) where the URDF says nothing
    }
  }

  // Collision geometry of every link of the robot, fixed links folded into their moving link.
  robot->clear_links();
  const fs::path urdf_dir = urdf_path.parent_path();
  // Links by frame (base first), then by name: a stable order on the wire.
  std::vector<std::tuple<int, std::string, urdf::LinkConstSharedPtr>> ordered;
  for (const auto& [name, link] : model->links_) {
    Eigen::Isometry3d unused;
    ordered.emplace_back(locate(link, &unused), name, link);
  }
  std::sort(ordered.begin(), ordered.end(),
            [](const auto& a, const auto& b) { return std::tie(std::get<0>(a), std::get<1>(a)) <
                                                       std::tie(std::get<0>(b), std::get<1>(b)); });
  for (const auto& [unused_frame, name, link] : ordered) {
    if (link->collision_array.empty()) continue;
    Eigen::Isometry3d in_frame;
    const int frame = locate(link, &in_frame);
    if (frame == -1) {
      ThrowInvalidArgument(field, where + ": link '" + name + "' has collision geometry but is not part of the robot below '" +
                                      source.base_link + "'");
    }
    if (frame < 0) {
      ThrowInvalidArgument(field, where + ": link '" + name +
                                      "' hangs on a movable joint outside the chain (not supported: "
                                      "describe opening fingers in the cell file's gripper block)");
    }
    v1::RobotLink* out = robot->add_links();
    out->set_name(name);
    out->set_frame(static_cast<uint32_t>(frame));
    for (size_t k = 0; k < link->collision_array.size(); ++k) {
      const urdf::Collision& c = *link->collision_array[k];
      const std::string what = where + ": link '" + name + "' collision[" + std::to_string(k) + "]";
      if (!c.geometry) ThrowInvalidArgument(field, what + " has no geometry");
      v1::LinkShape* shape = out->add_collision();
      kinematics::PoseToProto(in_frame * ToIsometry(c.origin), shape->mutable_origin());
      switch (c.geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& b = static_cast<const urdf::Box&>(*c.geometry);
          shape->mutable_shape()->mutable_box()->set_x(b.dim.x);
          shape->mutable_shape()->mutable_box()->set_y(b.dim.y);
          shape->mutable_shape()->mutable_box()->set_z(b.dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cy = static_cast<const urdf::Cylinder&>(*c.geometry);
          shape->mutable_shape()->mutable_cylinder()->set_radius(cy.radius);
          shape->mutable_shape()->mutable_cylinder()->set_length(cy.length);
          break;
        }
        case urdf::Geometry::SPHERE:
          shape->mutable_shape()->mutable_sphere()->set_radius(
              static_cast<const urdf::Sphere&>(*c.geometry).radius);
          break;
        case urdf::Geometry::MESH: {
          const auto& m = static_cast<const urdf::Mesh&>(*c.geometry);
          const std::string mwhat = what + " mesh '" + m.filename + "'";
          const Resolved r = ResolveUri(m.filename, source, urdf_dir, field, mwhat);
          const std::string bytes = ReadFile(r.path, field, mwhat);
          const Eigen::Vector3d scale(m.scale.x, m.scale.y, m.scale.z);
          if (!(scale.minCoeff() > 0) || !scale.allFinite()) {
            ThrowInvalidArgument(field, mwhat + ": scale must be positive and finite");
          }
          if (r.ext == "stl" && scale == Eigen::Vector3d::Ones()) {
            shape->mutable_shape()->mutable_mesh()->set_stl(bytes);  // as the file has it
          } else {
            // DAE, OBJ, or a non-uniform scale: read with assimp, scale, send as binary STL.
            collision::TriangleMesh mesh;
            try {
              mesh = collision::LoadMeshBytes(bytes, r.ext, 1.0, field);
            } catch (const StatusError& e) {
              ThrowInvalidArgument(field, mwhat + ": " + e.status().message);
            }
            for (Eigen::Vector3d& v : mesh.vertices) v = v.cwiseProduct(scale);
            shape->mutable_shape()->mutable_mesh()->set_stl(collision::ToBinaryStl(mesh));
          }
          break;
        }
      }
    }
  }
}

void AddPackagePaths(const std::vector<std::string>& items, const std::string& field,
                     UrdfRobotSource* source) {
  for (const std::string& p : items) {
    const size_t eq = p.find('=');
    if (eq == std::string::npos) ThrowInvalidArgument(field, "needs NAME=FOLDER, got '" + p + "'");
    source->package_paths[p.substr(0, eq)] = p.substr(eq + 1);
  }
}

}  // namespace cellplan::config
