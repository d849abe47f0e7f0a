#include "common/config/cell_file.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

#include "common/collision/cell_model.h"
#include "common/config/sphere_file.h"
#include "common/config/urdf_robot.h"
#include "common/kinematics/robot_proto.h"
#include "common/status/status.h"

namespace cellplan::config {
namespace {

namespace fs = std::filesystem;

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}
std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Walks the YAML tree into the protos. Every node visited is remembered under the proto field path
// it fills, so errors found later by the proto validators can still be pointed at a line.
class Parser {
 public:
  Parser(std::string source, std::string base_dir)
      : source_(std::move(source)), base_dir_(std::move(base_dir)) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& key_path,
                         const std::string& why) const {
    std::string where = source_;
    if (node.IsDefined() && node.Mark().line >= 0) {
      where += ":" + std::to_string(node.Mark().line + 1);
    }
    // The key path is the status field; ToString() shows "field: file:line: why".
    ThrowInvalidArgument(key_path, where + ": " + why);
  }

  void Remember(const std::string& proto_path, const YAML::Node& node, const std::string& key_path) {
    marks_[proto_path] = {key_path, node.Mark()};
  }

  // Rethrows a validator's error with the file, the YAML key path and the line of the nearest node.
  [[noreturn]] void Relocate(const StatusError& e) const {
    std::string path = e.status().field;
    while (!path.empty()) {
      auto it = marks_.find(path);
      if (it != marks_.end()) {
        const std::string& key = it->second.first;
        std::string where = source_;
        if (it->second.second.line >= 0) where += ":" + std::to_string(it->second.second.line + 1);
        ThrowInvalidArgument(key, where + ": " + e.status().message + " (" + e.status().field + ")");
      }
      const size_t cut = path.find_last_of(".[");
      if (cut == std::string::npos) break;
      path.resize(cut);
    }
    ThrowInvalidArgument(e.status().field, source_ + ": " + e.status().message);
  }

  void CheckKeys(const YAML::Node& map, const std::string& key_path,
                 std::initializer_list<const char*> allowed) const {
    if (!map.IsMap()) Fail(map, key_path, "expected a mapping");
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      bool ok = false;
      std::string list;
      for (const char* a : allowed) {
        ok = ok || key == a;
        list += (list.empty() ? "" : ", ") + std::string(a);
      }
      if (!ok) {
        Fail(kv.first, Join(key_path, key), "unknown key '" + key + "' (allowed: " + list + ")");
      }
    }
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string Index(const std::string& path, size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

  double Number(const YAML::Node& n, const std::string& key_path) const {
    if (!n.IsScalar()) Fail(n, key_path, "expected a number");
    double v;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      Fail(n, key_path, "expected a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) Fail(n, key_path, "must be finite, got '" + n.Scalar() + "'");
    return v;
  }
  double Positive(const YAML::Node& n, const std::string& key_path) const {
    const double v = Number(n, key_path);
    if (v <= 0) Fail(n, key_path, "must be > 0, got " + n.Scalar());
    return v;
  }
  double NonNegative(const YAML::Node& n, const std::string& key_path) const {
    const double v = Number(n, key_path);
    if (v < 0) Fail(n, key_path, "must be >= 0, got " + n.Scalar());
    return v;
  }
  std::string String(const YAML::Node& n, const std::string& key_path) const {
    if (!n.IsScalar()) Fail(n, key_path, "expected a string");
    return n.Scalar();
  }
  std::vector<double> Numbers(const YAML::Node& n, const std::string& key_path, size_t count) const {
    if (!n.IsSequence()) Fail(n, key_path, "expected a list of " + std::to_string(count) + " numbers");
    if (count > 0 && n.size() != count) {
      Fail(n, key_path, "expected " + std::to_string(count) + " numbers, got " +
                            std::to_string(n.size()));
    }
    std::vector<double> out;
    for (size_t i = 0; i < n.size(); ++i) out.push_back(Number(n[i], Index(key_path, i)));
    return out;
  }

  // {xyz: [x, y, z], rpy: [roll, pitch, yaw]} (R = Rz(yaw) Ry(pitch) Rx(roll)), a 4x4 list of rows,
  // or 16 numbers row-major.
  void Pose(const YAML::Node& n, const std::string& key_path, const std::string& proto_path,
            v1::Pose* out) {
    Remember(proto_path, n, key_path);
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    if (n.IsMap()) {
      CheckKeys(n, key_path, {"xyz", "rpy"});
      Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
      if (n["xyz"]) {
        const auto v = Numbers(n["xyz"], Join(key_path, "xyz"), 3);
        t.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
      }
      if (n["rpy"]) {
        const auto r = Numbers(n["rpy"], Join(key_path, "rpy"), 3);
        t.linear() = (Eigen::AngleAxisd(r[2], Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(r[1], Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(r[0], Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
      }
      m = t.matrix();
    } else if (n.IsSequence() && n.size() == 4) {
      for (int r = 0; r < 4; ++r) {
        const auto row = Numbers(n[r], Index(key_path, r), 4);
        for (int c = 0; c < 4; ++c) m(r, c) = row[c];
      }
    } else if (n.IsSequence() && n.size() == 16) {
      const auto v = Numbers(n, key_path, 16);
      for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = v[i];
    } else {
      Fail(n, key_path, "expected {xyz: [..], rpy: [..]}, a 4x4 list of rows or 16 numbers");
    }
    out->clear_m();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) out->add_m(m(r, c));
    }
    try {
      kinematics::PoseFromProto(*out, proto_path);
    } catch (const StatusError& e) {
      Fail(n, key_path, e.status().message);
    }
  }

  // Reads the STL bytes of a mesh file named relative to the cell file's folder.
  std::string ReadMesh(const YAML::Node& n, const std::string& key_path) const {
    const std::string rel = String(n, key_path);
    fs::path p(rel);
    if (p.is_relative() && !base_dir_.empty()) p = fs::path(base_dir_) / p;
    std::ifstream in(p, std::ios::binary);
    if (!in) Fail(n, key_path, "cannot read '" + p.string() + "': " + std::strerror(errno));
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.empty()) Fail(n, key_path, "cannot read '" + p.string() + "': the file is empty");
    return bytes;
  }

  // One of box / cylinder / sphere / mesh, as keys of `n` (an obstacle or a workpiece type).
  void Shape(const YAML::Node& n, const std::string& key_path, const std::string& proto_path,
             v1::Shape* out) {
    int kinds = 0;
    for (const char* k : {"box", "cylinder", "sphere", "mesh"}) kinds += n[k] ? 1 : 0;
    if (kinds == 0) Fail(n, key_path, "missing shape: give one of box, cylinder, sphere, mesh");
    if (kinds > 1) Fail(n, key_path, "give exactly one of box, cylinder, sphere, mesh");
    if (const YAML::Node b = n["box"]) {
      const std::string kp = Join(key_path, "box");
      Remember(proto_path, b, kp);
      const auto v = Numbers(b, kp, 3);
      for (int i = 0; i < 3; ++i) {
        if (v[i] <= 0) Fail(b[i], Index(kp, i), "box sizes must be > 0, got " + b[i].Scalar());
      }
      out->mutable_box()->set_x(v[0]);
      out->mutable_box()->set_y(v[1]);
      out->mutable_box()->set_z(v[2]);
    } else if (const YAML::Node c = n["cylinder"]) {
      const std::string kp = Join(key_path, "cylinder");
      Remember(proto_path, c, kp);
      CheckKeys(c, kp, {"radius", "length"});
      if (!c["radius"]) Fail(c, kp, "missing key 'radius'");
      if (!c["length"]) Fail(c, kp, "missing key 'length'");
      out->mutable_cylinder()->set_radius(Positive(c["radius"], Join(kp, "radius")));
      out->mutable_cylinder()->set_length(Positive(c["length"], Join(kp, "length")));
    } else if (const YAML::Node s = n["sphere"]) {
      const std::string kp = Join(key_path, "sphere");
      Remember(proto_path, s, kp);
      CheckKeys(s, kp, {"radius"});
      if (!s["radius"]) Fail(s, kp, "missing key 'radius'");
      out->mutable_sphere()->set_radius(Positive(s["radius"], Join(kp, "radius")));
    } else if (const YAML::Node m = n["mesh"]) {
      const std::string kp = Join(key_path, "mesh");
      Remember(proto_path, m, kp);
      CheckKeys(m, kp, {"path", "scale"});
      if (!m["path"]) Fail(m, kp, "missing key 'path'");
      out->mutable_mesh()->set_stl(ReadMesh(m["path"], Join(kp, "path")));
      if (m["scale"]) out->mutable_mesh()->set_scale(Positive(m["scale"], Join(kp, "scale")));
    }
  }

  void Robot(const YAML::Node& n, v1::RobotModel* robot, bool* has_tcp) {
    const std::string kp = "robot";
    Remember("robot", n, kp);
    CheckKeys(n, kp, {"preset", "base_pose", "tcp_offset_z", "joint_limits", "v_max", "a_max", "dh",
                      "joint_names", "link_meshes", "urdf", "base_link", "tip_link",
                      "controller_frame", "package_paths", "self_collision", "spheres",
                      "collision_check"});
    if (n["urdf"]) {
      Urdf(n, robot);
    } else {
      for (const char* key : {"base_link", "tip_link", "controller_frame", "package_paths", "self_collision",
                              "spheres", "collision_check"}) {
        if (n[key]) Fail(n[key], Join(kp, key), std::string("'") + key + "' needs 'urdf'");
      }
    }
    if (n["preset"]) {
      Remember("robot.preset", n["preset"], "robot.preset");
      robot->set_preset(String(n["preset"], "robot.preset"));
    }
    if (n["base_pose"]) Pose(n["base_pose"], "robot.base_pose", "robot.base_pose", robot->mutable_base_pose());
    if (n["tcp_offset_z"]) {
      Remember("robot.tcp_offset_z", n["tcp_offset_z"], "robot.tcp_offset_z");
      robot->set_tcp_offset_z(Number(n["tcp_offset_z"], "robot.tcp_offset_z"));
      *has_tcp = true;
    }
    if (const YAML::Node l = n["joint_limits"]) {
      Remember("robot.limits", l, "robot.joint_limits");
      if (!l.IsSequence()) Fail(l, "robot.joint_limits", "expected a list of [lower, upper]");
      robot->clear_limits();  // the file overrides the URDF's limits
      for (size_t i = 0; i < l.size(); ++i) {
        const std::string ek = Index("robot.joint_limits", i);
        Remember(Index("robot.limits", i), l[i], ek);
        v1::JointLimit* lim = robot->add_limits();
        if (l[i].IsMap()) {
          CheckKeys(l[i], ek, {"lower", "upper"});
          if (!l[i]["lower"] || !l[i]["upper"]) Fail(l[i], ek, "needs lower and upper");
          lim->set_lower(Number(l[i]["lower"], Join(ek, "lower")));
          lim->set_upper(Number(l[i]["upper"], Join(ek, "upper")));
        } else {
          const auto v = Numbers(l[i], ek, 2);
          lim->set_lower(v[0]);
          lim->set_upper(v[1]);
        }
        if (lim->lower() > lim->upper()) Fail(l[i], ek, "lower exceeds upper");
      }
    }
    for (const char* key : {"v_max", "a_max"}) {
      if (const YAML::Node v = n[key]) {
        const std::string ek = Join(kp, key);
        Remember(ek, v, ek);
        const auto values = Numbers(v, ek, 0);
        if (std::string(key) == "v_max") robot->clear_v_max();  // overrides the URDF's velocities
        for (size_t i = 0; i < values.size(); ++i) {
          Remember(Index(ek, i), v[i], Index(ek, i));
          if (values[i] <= 0) Fail(v[i], Index(ek, i), "must be > 0, got " + v[i].Scalar());
          (std::string(key) == "v_max" ? robot->add_v_max(values[i]) : robot->add_a_max(values[i]));
        }
      }
    }
    if (const YAML::Node dh = n["dh"]) {
      Remember("robot.dh", dh, "robot.dh");
      if (!dh.IsSequence()) Fail(dh, "robot.dh", "expected a list of {d, a, alpha, theta_offset}");
      for (size_t i = 0; i < dh.size(); ++i) {
        const std::string ek = Index("robot.dh", i);
        Remember(ek, dh[i], ek);
        CheckKeys(dh[i], ek, {"d", "a", "alpha", "theta_offset"});
        v1::DhRow* row = robot->add_dh();
        if (dh[i]["d"]) row->set_d(Number(dh[i]["d"], Join(ek, "d")));
        if (dh[i]["a"]) row->set_a(Number(dh[i]["a"], Join(ek, "a")));
        if (dh[i]["alpha"]) row->set_alpha(Number(dh[i]["alpha"], Join(ek, "alpha")));
        if (dh[i]["theta_offset"]) {
          row->set_theta_offset(Number(dh[i]["theta_offset"], Join(ek, "theta_offset")));
        }
      }
    }
    if (const YAML::Node names = n["joint_names"]) {
      Remember("robot.joint_names", names, "robot.joint_names");
      if (!names.IsSequence()) Fail(names, "robot.joint_names", "expected a list of names");
      robot->clear_joint_names();  // overrides the URDF's names
      for (size_t i = 0; i < names.size(); ++i) {
        robot->add_joint_names(String(names[i], Index("robot.joint_names", i)));
      }
    }
    if (const YAML::Node lm = n["link_meshes"]) {
      Remember("robot.link_meshes", lm, "robot.link_meshes");
      if (!lm.IsSequence()) Fail(lm, "robot.link_meshes", "expected a list of {link, path, scale, offset}");
      for (size_t i = 0; i < lm.size(); ++i) {
        const std::string ek = Index("robot.link_meshes", i);
        const std::string pp = Index("robot.link_meshes", i);
        Remember(pp, lm[i], ek);
        CheckKeys(lm[i], ek, {"link", "path", "scale", "offset"});
        if (!lm[i]["link"]) Fail(lm[i], ek, "missing key 'link'");
        if (!lm[i]["path"]) Fail(lm[i], ek, "missing key 'path'");
        v1::LinkMesh* out = robot->add_link_meshes();
        const double link = Number(lm[i]["link"], Join(ek, "link"));
        if (link != std::floor(link) || link < 0 || link > 6) {
          Fail(lm[i]["link"], Join(ek, "link"), "must be an integer 0 (base) .. 6");
        }
        out->set_link(static_cast<uint32_t>(link));
        out->mutable_mesh()->set_stl(ReadMesh(lm[i]["path"], Join(ek, "path")));
        Remember(pp + ".mesh", lm[i]["path"], Join(ek, "path"));
        if (lm[i]["scale"]) out->mutable_mesh()->set_scale(Positive(lm[i]["scale"], Join(ek, "scale")));
        if (lm[i]["offset"]) Pose(lm[i]["offset"], Join(ek, "offset"), pp + ".offset", out->mutable_offset());
      }
    }
  }

  // robot.urdf with base_link, tip_link, [controller_frame], [package_paths], [self_collision].
  void Urdf(const YAML::Node& n, v1::RobotModel* robot) {
    for (const char* key : {"preset", "dh", "link_meshes"}) {
      if (n[key]) Fail(n[key], Join("robot", key), std::string("'") + key + "' cannot be combined with 'urdf'");
    }
    UrdfRobotSource src;
    src.urdf_path = Resolve(String(n["urdf"], "robot.urdf"));
    if (!n["base_link"]) Fail(n, "robot", "'urdf' needs 'base_link' (e.g. base_link)");
    if (!n["tip_link"]) Fail(n, "robot", "'urdf' needs 'tip_link' (e.g. tool0)");
    src.base_link = String(n["base_link"], "robot.base_link");
    src.tip_link = String(n["tip_link"], "robot.tip_link");
    if (n["controller_frame"]) src.controller_frame = String(n["controller_frame"], "robot.controller_frame");
    if (const YAML::Node pp = n["package_paths"]) {
      if (!pp.IsMap()) Fail(pp, "robot.package_paths", "expected a mapping {package: folder}");
      for (const auto& kv : pp) {
        const std::string pkg = kv.first.as<std::string>();
        src.package_paths[pkg] = Resolve(String(kv.second, "robot.package_paths." + pkg));
      }
    }
    try {
      LoadUrdfRobot(src, "robot.urdf", robot);
    } catch (const StatusError& e) {
      Fail(n["urdf"], e.status().field, e.status().message);
    }
    if (const YAML::Node sc = n["self_collision"]) SelfCollision(sc);
    if (const YAML::Node sp = n["spheres"]) {
      // Pinned covering spheres (cellplan-fit-spheres); a stale file names the link.
      try {
        ApplySphereFile(Resolve(String(sp, "robot.spheres")), "robot.spheres", robot);
      } catch (const StatusError& e) {
        Fail(sp, "robot.spheres", e.status().message);
      }
    }
    if (const YAML::Node cc = n["collision_check"]) {
      Remember("robot.collision_check", cc, "robot.collision_check");
      const std::string mode = String(cc, "robot.collision_check");
      if (mode == "spheres") {
        robot->set_collision_check(v1::COLLISION_CHECK_SPHERES);
      } else if (mode == "exact") {
        robot->set_collision_check(v1::COLLISION_CHECK_EXACT);
      } else {
        Fail(cc, "robot.collision_check", "expected 'spheres' or 'exact', got '" + mode + "'");
      }
    }
  }

  // A pinned self-collision file (written by cellplan-robot-pairs): its disabled pairs become
  // allowed pairs of the cell.
  void SelfCollision(const YAML::Node& n) {
    const std::string path = Resolve(String(n, "robot.self_collision"));
    YAML::Node doc;
    try {
      doc = YAML::LoadFile(path);
    } catch (const YAML::Exception& e) {
      Fail(n, "robot.self_collision", "cannot read '" + path + "': " + e.msg);
    }
    const YAML::Node pairs = doc["disabled_pairs"];
    if (!pairs || !pairs.IsSequence()) {
      Fail(n, "robot.self_collision", "'" + path + "' has no list 'disabled_pairs'");
    }
    for (size_t i = 0; i < pairs.size(); ++i) {
      const YAML::Node p = pairs[i];
      const std::string kp = "robot.self_collision.disabled_pairs[" + std::to_string(i) + "]";
      if (!p.IsMap() || !p["a"] || !p["b"]) Fail(n, kp, "expected {a, b, reason}");
      self_pairs_.emplace_back(String(p["a"], kp + ".a"), String(p["b"], kp + ".b"));
    }
  }

  std::string Resolve(const std::string& rel) const {
    fs::path p(rel);
    if (p.is_relative() && !base_dir_.empty()) p = fs::path(base_dir_) / p;
    return p.lexically_normal().string();
  }

  void Cell(const YAML::Node& root, v1::CellModel* cell) {
    for (const auto& [a, b] : self_pairs_) {
      v1::AllowedPair* p = cell->add_allowed_collisions();
      p->set_a(a);
      p->set_b(b);
    }
    if (root["name"]) cell->set_name(String(root["name"], "name"));
    if (const YAML::Node g = root["gripper"]) {
      Remember("cell.gripper", g, "gripper");
      CheckKeys(g, "gripper", {"length", "open_width", "closed_width", "release_width", "body", "finger"});
      v1::Gripper* out = cell->mutable_gripper();
      if (!g["length"]) Fail(g, "gripper", "missing key 'length'");
      out->set_length(Positive(g["length"], "gripper.length"));
      if (g["open_width"]) out->set_open_width(NonNegative(g["open_width"], "gripper.open_width"));
      if (g["closed_width"]) {
        out->set_closed_width(NonNegative(g["closed_width"], "gripper.closed_width"));
      }
      if (g["release_width"]) {
        out->set_release_width(NonNegative(g["release_width"], "gripper.release_width"));
      }
      for (const char* key : {"open_width", "closed_width", "release_width"}) {
        if (g[key]) Remember(std::string("cell.gripper.") + key, g[key], Join("gripper", key));
      }
      for (const char* key : {"body", "finger"}) {
        if (const YAML::Node b = g[key]) {
          const std::string kp = Join("gripper", key);
          Remember(std::string("cell.gripper.") + key, b, kp);
          const auto v = Numbers(b, kp, 3);
          for (int i = 0; i < 3; ++i) {
            if (v[i] <= 0) Fail(b[i], Index(kp, i), "must be > 0, got " + b[i].Scalar());
          }
          v1::Box* box = std::string(key) == "body" ? out->mutable_body() : out->mutable_finger();
          box->set_x(v[0]);
          box->set_y(v[1]);
          box->set_z(v[2]);
        }
      }
    }
    if (const YAML::Node obs = root["obstacles"]) {
      if (!obs.IsSequence()) Fail(obs, "obstacles", "expected a list");
      for (size_t i = 0; i < obs.size(); ++i) {
        const std::string kp = Index("obstacles", i), pp = Index("cell.obstacles", i);
        Remember(pp, obs[i], kp);
        CheckKeys(obs[i], kp, {"name", "box", "cylinder", "sphere", "mesh", "pose"});
        v1::Obstacle* o = cell->add_obstacles();
        if (!obs[i]["name"]) Fail(obs[i], kp, "missing key 'name'");
        o->set_name(String(obs[i]["name"], Join(kp, "name")));
        Remember(pp + ".name", obs[i]["name"], Join(kp, "name"));
        Shape(obs[i], kp, pp + ".shape", o->mutable_shape());
        if (obs[i]["pose"]) Pose(obs[i]["pose"], Join(kp, "pose"), pp + ".pose", o->mutable_pose());
      }
    }
    if (const YAML::Node types = root["workpiece_types"]) {
      if (!types.IsSequence()) Fail(types, "workpiece_types", "expected a list");
      for (size_t i = 0; i < types.size(); ++i) {
        const std::string kp = Index("workpiece_types", i), pp = Index("cell.workpiece_types", i);
        Remember(pp, types[i], kp);
        CheckKeys(types[i], kp, {"name", "box", "cylinder", "sphere", "mesh", "grasp_offset"});
        v1::WorkpieceType* t = cell->add_workpiece_types();
        if (!types[i]["name"]) Fail(types[i], kp, "missing key 'name'");
        t->set_name(String(types[i]["name"], Join(kp, "name")));
        Remember(pp + ".name", types[i]["name"], Join(kp, "name"));
        Shape(types[i], kp, pp + ".shape", t->mutable_shape());
        if (types[i]["grasp_offset"]) {
          Pose(types[i]["grasp_offset"], Join(kp, "grasp_offset"), pp + ".grasp_offset",
               t->mutable_grasp_offset());
        }
      }
    }
    if (const YAML::Node allowed = root["allowed_collisions"]) {
      if (!allowed.IsSequence()) Fail(allowed, "allowed_collisions", "expected a list of [a, b]");
      for (size_t i = 0; i < allowed.size(); ++i) {
        const std::string kp = Index("allowed_collisions", i);
        Remember(Index("cell.allowed_collisions", i), allowed[i], kp);
        // [a, b]: in every segment; {pair: [a, b], during: [kinds]}: only in those segments.
        YAML::Node pair = allowed[i];
        std::string pk = kp;
        if (allowed[i].IsMap()) {
          CheckKeys(allowed[i], kp, {"pair", "during"});
          if (!allowed[i]["pair"]) Fail(allowed[i], kp, "missing key 'pair'");
          pair.reset(allowed[i]["pair"]);  // reset, not =: = would overwrite the entry
          pk = Join(kp, "pair");
        }
        if (!pair.IsSequence() || pair.size() != 2) {
          Fail(pair, pk, "expected a pair [a, b] of body names");
        }
        v1::AllowedPair* p = cell->add_allowed_collisions();
        p->set_a(String(pair[0], Index(pk, 0)));
        p->set_b(String(pair[1], Index(pk, 1)));
        if (allowed[i].IsMap() && allowed[i]["during"]) {
          const YAML::Node during = allowed[i]["during"];
          const std::string dk = Join(kp, "during");
          if (!during.IsSequence() || during.size() == 0) {
            Fail(during, dk, "expected a non-empty list of segment kinds (transfer, grasp_approach, "
                             "grasp_retreat, put_approach, put_retreat)");
          }
          for (size_t k = 0; k < during.size(); ++k) {
            const std::string name = String(during[k], Index(dk, k));
            v1::SegmentKind kind;
            if (!v1::SegmentKind_Parse("SEGMENT_KIND_" + Upper(name), &kind) || name != Lower(name)) {
              Fail(during[k], Index(dk, k),
                   "unknown segment kind '" + name +
                       "' (transfer, grasp_approach, grasp_retreat, put_approach, put_retreat)");
            }
            p->add_during(kind);
          }
        }
      }
    }
    if (const YAML::Node z = root["contact_zone"]) {
      Remember("cell.contact_zone", z, "contact_zone");
      cell->set_contact_zone(Positive(z, "contact_zone"));
    }
    if (const YAML::Node m = root["safety_margin"]) {
      Remember("cell.safety_margin", m, "safety_margin");
      const double v = NonNegative(m, "safety_margin");
      // The wire's 0 means "default"; a file that says 0 means exactly none.
      if (v == 0) {
        cell->set_no_safety_margin(true);
      } else {
        cell->set_safety_margin(v);
      }
    }
  }

 private:
  std::string source_;
  std::string base_dir_;
  std::map<std::string, std::pair<std::string, YAML::Mark>> marks_;
  std::vector<std::pair<std::string, std::string>> self_pairs_;
};

}  // namespace

CellFile ParseCellYaml(const std::string& yaml_text, const std::string& base_dir,
                       const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    ThrowInvalidArgument("", source_name + ":" + std::to_string(e.mark.line + 1) +
                                 ": YAML syntax error: " + e.msg);
  }
  Parser p(source_name, base_dir);
  if (!root.IsMap()) p.Fail(root, "(top)", "expected a mapping with robot, gripper, obstacles, ...");
  p.CheckKeys(root, "", {"name", "robot", "gripper", "obstacles", "workpiece_types",
                         "allowed_collisions", "safety_margin", "contact_zone"});
  if (!root["robot"]) p.Fail(root, "robot", "missing key 'robot'");
  CellFile out;
  bool has_tcp = false;
  try {
    p.Robot(root["robot"], &out.robot, &has_tcp);
    p.Cell(root, &out.cell);
  } catch (const YAML::Exception& e) {
    // Type conversions the parser did not anticipate; still say where.
    ThrowInvalidArgument("", source_name + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  // The TCP sits at the gripper's tip unless the file says otherwise.
  if (!has_tcp) out.robot.set_tcp_offset_z(out.cell.gripper().length());

  // Full validation by the same converters the services use, with errors pointed at the file.
  try {
    kinematics::RobotFromProto(out.robot, "robot");
    collision::RobotGeometryFromProto(out.robot, "robot");
    collision::CellFromProto(out.cell, "cell");
  } catch (const StatusError& e) {
    p.Relocate(e);
  }
  return out;
}

CellFile LoadCellFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInvalidArgument("", "cannot read cell file '" + path + "': " + std::strerror(errno));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return ParseCellYaml(text, fs::path(path).parent_path().string(), path);
}

std::string CellContentHash(const v1::RobotModel& robot, const v1::CellModel& cell) {
  // FNV-1a 64 over the deterministic serialisations, each prefixed by its length.
  uint64_t h = 0xcbf29ce484222325ULL;
  const auto mix = [&h](const std::string& bytes) {
    const uint64_t n = bytes.size();
    for (int i = 0; i < 8; ++i) {
      h ^= (n >> (8 * i)) & 0xff;
      h *= 0x100000001b3ULL;
    }
    for (unsigned char c : bytes) {
      h ^= c;
      h *= 0x100000001b3ULL;
    }
  };
  const auto serialise = [](const google::protobuf::Message& msg) {
    std::string out;
    {
      google::protobuf::io::StringOutputStream stream(&out);
      google::protobuf::io::CodedOutputStream coded(&stream);
      coded.SetSerializationDeterministic(true);
      msg.SerializeToCodedStream(&coded);
    }
    return out;
  };
  mix(serialise(robot));
  // The cell's name changes no geometry: cells that differ only in it share caches and roadmaps.
  if (cell.name().empty()) {
    mix(serialise(cell));
  } else {
    v1::CellModel unnamed = cell;
    unnamed.clear_name();
    mix(serialise(unnamed));
  }
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace cellplan::config
