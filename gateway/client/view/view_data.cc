#include "gateway/client/view/view_data.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>

#include "common/collision/cell_model.h"
#include "common/collision/collision_model.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "common/status/status.h"
#include "gateway/client/plan_output.h"

namespace cellplan::client::view {
namespace {

using nlohmann::json;
using collision::Shape;

[[noreturn]] void Bad(const std::string& field, const std::string& problem) {
  ThrowInvalidArgument(field, "plan.json: " + field + ": " + problem);
}

const json& Member(const json& obj, const char* key, const std::string& field) {
  if (!obj.is_object() || !obj.contains(key)) Bad(field + "." + key, "missing");
  return obj[key];
}

std::string String(const json& obj, const char* key, const std::string& field) {
  const json& v = Member(obj, key, field);
  if (!v.is_string()) Bad(field + "." + key, "must be a string");
  return v.get<std::string>();
}

double Number(const json& v, const std::string& field) {
  if (!v.is_number()) Bad(field, "must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) Bad(field, "must be finite");
  return x;
}

std::vector<double> Numbers(const json& v, size_t n, const std::string& field) {
  if (!v.is_array() || v.size() != n) Bad(field, "must be an array of " + std::to_string(n) + " numbers");
  std::vector<double> out;
  for (size_t i = 0; i < n; ++i) out.push_back(Number(v[i], field + "[" + std::to_string(i) + "]"));
  return out;
}

Eigen::Isometry3d Pose16(const json& v, const std::string& field) {
  const auto m = Numbers(v, 16, field);
  v1::Pose p;
  for (double x : m) p.add_m(x);
  return kinematics::PoseFromProto(p, field);
}

// Row-major 4x4 with 6 decimals (0.001 mm): small and exact enough for static geometry.
json PoseJson(const Eigen::Isometry3d& pose) {
  json a = json::array();
  const Eigen::Matrix4d& m = pose.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.push_back(std::round(m(r, c) * 1e6) / 1e6);
  return a;
}

json Vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

class MeshTable {
 public:
  explicit MeshTable(int max_triangles) : max_triangles_(max_triangles) {}
  int Add(const collision::TriangleMesh& mesh, const std::string& owner) {
    triangles_ += mesh.triangles.size();
    if (triangles_ > static_cast<size_t>(max_triangles_)) {
      ThrowInvalidArgument(owner, "the meshes have more than " + std::to_string(max_triangles_) +
                                      " triangles together (" + owner + " brings the total to " +
                                      std::to_string(triangles_) + "); the viewer page embeds at most that");
    }
    std::vector<float> pos;
    pos.reserve(mesh.vertices.size() * 3);
    for (const auto& v : mesh.vertices)
      for (int k = 0; k < 3; ++k) pos.push_back(static_cast<float>(v[k]));
    std::vector<float> idx;  // float32 holds indices exactly below 2^24
    if (mesh.vertices.size() >= (1u << 24)) ThrowInvalidArgument(owner, "mesh has too many vertices");
    idx.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles)
      for (int k = 0; k < 3; ++k) idx.push_back(static_cast<float>(t[k]));
    meshes_.push_back({{"owner", owner},
                       {"vertices", mesh.vertices.size()},
                       {"triangles", mesh.triangles.size()},
                       {"positions", Float32Base64(pos)},
                       {"indices", Float32Base64(idx)}});
    return static_cast<int>(meshes_.size()) - 1;
  }
  json Take() { return std::move(meshes_); }

 private:
  int max_triangles_;
  size_t triangles_ = 0;
  json meshes_ = json::array();
};

json ShapeJson(const Shape& s, const Eigen::Isometry3d& pose, MeshTable* meshes,
               const std::string& owner) {
  json j;
  switch (s.kind) {
    case Shape::Kind::kBox: j = {{"kind", "box"}, {"size", Vec3(s.box_size)}}; break;
    case Shape::Kind::kCylinder:
      j = {{"kind", "cylinder"}, {"radius", s.radius}, {"length", s.length}};
      break;
    case Shape::Kind::kSphere: j = {{"kind", "sphere"}, {"radius", s.radius}}; break;
    case Shape::Kind::kCapsule:
      j = {{"kind", "capsule"}, {"radius", s.radius}, {"length", s.length}};
      break;
    case Shape::Kind::kMesh: j = {{"kind", "mesh"}, {"mesh", meshes->Add(s.mesh, owner)}}; break;
  }
  j["pose"] = PoseJson(pose);
  return j;
}

struct PlanSegment {
  std::string from, to, holding, planner, kind;
  std::vector<v1::TrajectoryPoint> points;
};

std::string DeriveKind(const PlanSegment& s) {
  if (!s.holding.empty()) return s.from == s.to ? "put-back" : "carry";
  if (s.to == "end") return "retreat";
  if (s.to.rfind("grasp:", 0) == 0) return "approach";
  return "move";
}

std::vector<PlanSegment> ReadSegments(const json& plan, int dof) {
  const json& segs = Member(plan, "segments", "plan");
  if (!segs.is_array()) Bad("segments", "must be an array");
  std::vector<PlanSegment> out;
  double last_t = -INFINITY;
  for (size_t k = 0; k < segs.size(); ++k) {
    const std::string f = "segments[" + std::to_string(k) + "]";
    const json& s = segs[k];
    PlanSegment p;
    p.from = String(s, "from", f);
    p.to = String(s, "to", f);
    p.planner = s.contains("planner") && s["planner"].is_string() ? s["planner"].get<std::string>() : "";
    if (s.contains("holding") && !s["holding"].is_null()) p.holding = String(s, "holding", f);
    if (s.contains("kind") && s["kind"].is_string()) p.kind = s["kind"].get<std::string>();
    if (p.kind.empty()) p.kind = DeriveKind(p);
    const json& pts = Member(s, "points", f);
    if (!pts.is_array() || pts.empty()) Bad(f + ".points", "must be a non-empty array");
    for (size_t i = 0; i < pts.size(); ++i) {
      const std::string pf = f + ".points[" + std::to_string(i) + "]";
      v1::TrajectoryPoint tp;
      tp.set_t(Number(Member(pts[i], "t", pf), pf + ".t"));
      if (tp.t() < last_t) Bad(pf + ".t", "times must not decrease");
      last_t = tp.t();
      for (double x : Numbers(Member(pts[i], "q", pf), dof, pf + ".q")) tp.add_q(x);
      if (pts[i].contains("qd") && pts[i]["qd"].is_array() && !pts[i]["qd"].empty()) {
        for (double x : Numbers(pts[i]["qd"], dof, pf + ".qd")) tp.add_qd(x);
      }
      p.points.push_back(std::move(tp));
    }
    out.push_back(std::move(p));
  }
  return out;
}

kinematics::Joints ToJoints(const std::vector<double>& q) {
  kinematics::Joints j;
  for (int i = 0; i < kinematics::kDof; ++i) j[i] = q[i];
  return j;
}

kinematics::Joints PointJoints(const v1::TrajectoryPoint& p) {
  return ToJoints(std::vector<double>(p.q().begin(), p.q().end()));
}

// Sample times of one segment: its first point, every 1/rate, its last point.
std::vector<double> SampleTimes(double t0, double t1, double dt) {
  std::vector<double> ts{t0};
  const int n = static_cast<int>(std::floor((t1 - t0) / dt));
  for (int i = 1; i <= n; ++i) {
    const double t = t0 + i * dt;
    if (t1 - t > 0.25 * dt) ts.push_back(t);
  }
  if (t1 > t0) ts.push_back(t1);
  return ts;
}

kinematics::Joints JointsAt(const std::vector<v1::TrajectoryPoint>& pts, double t, size_t* cursor) {
  while (*cursor + 2 < pts.size() && pts[*cursor + 1].t() <= t) ++*cursor;
  const size_t b = std::min(*cursor + 1, pts.size() - 1);
  return ToJoints(InterpolateTrajectory(pts[*cursor], pts[b], t));
}

void AppendPose(const Eigen::Isometry3d& p, std::vector<float>* out) {
  const Eigen::Quaterniond q(p.linear());
  const Eigen::Vector3d t = p.translation();
  for (double x : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) out->push_back(static_cast<float>(x));
}

}  // namespace

std::string Float32Base64(const std::vector<float>& values) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string bytes(values.size() * 4, '\0');
  for (size_t i = 0; i < values.size(); ++i) {
    uint32_t u;
    std::memcpy(&u, &values[i], 4);
    for (int k = 0; k < 4; ++k) bytes[4 * i + k] = static_cast<char>((u >> (8 * k)) & 0xff);  // little-endian
  }
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t b0 = static_cast<uint8_t>(bytes[i]);
    const uint32_t b1 = i + 1 < bytes.size() ? static_cast<uint8_t>(bytes[i + 1]) : 0;
    const uint32_t b2 = i + 2 < bytes.size() ? static_cast<uint8_t>(bytes[i + 2]) : 0;
    const uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

std::vector<float> Float32FromBase64(const std::string& text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string bytes;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : text) {
    const int v = value(c);
    if (v < 0) continue;
    acc = (acc << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bytes += static_cast<char>((acc >> bits) & 0xff);
    }
  }
  std::vector<float> out(bytes.size() / 4);
  for (size_t i = 0; i < out.size(); ++i) {
    uint32_t u = 0;
    for (int k = 0; k < 4; ++k) u |= static_cast<uint32_t>(static_cast<uint8_t>(bytes[4 * i + k])) << (8 * k);
    std::memcpy(&out[i], &u, 4);
  }
  return out;
}

ViewData BuildViewData(const json& plan, const v1::RobotModel& robot_msg, const v1::CellModel& cell_msg,
                       const v1::Task* task, const ViewOptions& options) {
  if (!plan.is_object()) Bad("plan", "must be a JSON object");
  const kinematics::RobotModel robot = kinematics::RobotFromProto(robot_msg, "robot");
  const collision::CellModel cell = collision::CellFromProto(cell_msg, "cell");
  const auto link_meshes = collision::LinkMeshesFromProto(robot_msg, "robot");
  // The services' own model (one constructor): URDF link geometry, link meshes, gripper, held pieces.
  const std::unique_ptr<collision::CollisionModel> checker =
      collision::CollisionModelFromProto(robot_msg, cell_msg);
  constexpr int kDof = kinematics::kDof;

  // The plan's robot must be the cell's: the page draws the cell's robot along the plan's joints.
  if (plan.contains("robot") && plan["robot"].is_object()) {
    const json& r = plan["robot"];
    if (r.contains("joint_names") && r["joint_names"].is_array() && r["joint_names"].size() != kDof) {
      Bad("robot.joint_names", "the plan has " + std::to_string(r["joint_names"].size()) +
                                   " joints; the cell's robot has " + std::to_string(kDof));
    }
    if (r.contains("base_pose") && r["base_pose"].is_array() && r["base_pose"].size() == 16) {
      const Eigen::Isometry3d b = Pose16(r["base_pose"], "robot.base_pose");
      if (!b.matrix().isApprox(robot.base.matrix(), 1e-6)) {
        Bad("robot.base_pose", "differs from the cell file's robot base_pose: was the plan made in this cell?");
      }
    }
  }

  ViewData out;
  json& doc = out.doc;
  doc["format"] = "cellplan.view/1";
  doc["title"] = options.title.empty() ? (cell.name.empty() ? "cellplan" : cell.name) : options.title;
  doc["status"] = plan.contains("status") && plan["status"].is_string() ? plan["status"] : json("OK");
  doc["frames"] = {"base", "shoulder", "upper_arm", "forearm", "wrist1", "wrist2", "wrist3", "flange", "tcp"};

  json jr;
  jr["model"] = robot.model;
  jr["joint_names"] = json::array();
  for (const auto& n : robot.joint_names) jr["joint_names"].push_back(n);
  for (const char* key : {"lower", "upper", "v_max", "a_max"}) jr[key] = json::array();
  for (int j = 0; j < kDof; ++j) {
    jr["lower"].push_back(robot.lower[j]);
    jr["upper"].push_back(robot.upper[j]);
    jr["v_max"].push_back(robot.v_max[j]);
    jr["a_max"].push_back(robot.a_max[j]);
  }
  doc["robot"] = jr;

  MeshTable meshes(options.max_mesh_triangles);

  // The robot's bodies: what the checker tests ("collision"), and the link meshes where the robot
  // has them with the checker's shapes elsewhere ("visual").
  json bodies = json::array();
  std::map<int, const collision::LinkMesh*> mesh_of_link;
  for (const auto& lm : link_meshes) mesh_of_link[lm.link] = &lm;
  std::map<int, int> shared_mesh_id;  // a link mesh the checker also uses is embedded once
  for (const auto& b : checker->RobotBodies()) {
    json jb;
    jb["name"] = b.name;
    jb["frame"] = b.frame;
    const bool held = b.name.rfind("held:", 0) == 0;
    const bool gripper = b.name.rfind("gripper.", 0) == 0;
    jb["group"] = held ? "held" : gripper ? "gripper" : "arm";
    if (held) jb["type"] = b.name.substr(5);
    jb["collision"] = json::array({ShapeJson(b.shape, b.local_open, &meshes, "robot body " + b.name)});
    if (!b.local_closed.isApprox(b.local_open)) jb["closed_pose"] = PoseJson(b.local_closed);
    const int link = (!held && !gripper) ? b.frame : -1;
    if (link >= 0 && mesh_of_link.count(link)) {
      const collision::LinkMesh& lm = *mesh_of_link[link];
      Shape s;
      s.kind = Shape::Kind::kMesh;
      if (b.shape.kind == Shape::Kind::kMesh) {
        jb["visual"] = jb["collision"];  // the checker uses this very mesh
      } else {
        s.mesh = lm.mesh;
        jb["visual"] = json::array({ShapeJson(s, lm.offset, &meshes, "robot.link_meshes link " + std::to_string(link))});
      }
    }
    bodies.push_back(std::move(jb));
  }
  doc["bodies"] = std::move(bodies);
  doc["has_visual_meshes"] = !link_meshes.empty();

  json obstacles = json::array();
  for (size_t i = 0; i < cell.obstacles.size(); ++i) {
    const auto& o = cell.obstacles[i];
    obstacles.push_back({{"name", o.name},
                         {"shapes", json::array({ShapeJson(o.shape, o.pose, &meshes,
                                                           "cell.obstacles[" + std::to_string(i) + "]")})}});
  }
  doc["obstacles"] = std::move(obstacles);

  json types = json::array();
  std::map<std::string, const collision::WorkpieceType*> type_of;
  for (size_t i = 0; i < cell.workpiece_types.size(); ++i) {
    const auto& t = cell.workpiece_types[i];
    type_of[t.name] = &t;
    types.push_back({{"name", t.name},
                     {"shapes", json::array({ShapeJson(t.shape, Eigen::Isometry3d::Identity(), &meshes,
                                                       "cell.workpiece_types[" + std::to_string(i) + "]")})}});
  }
  doc["workpiece_types"] = std::move(types);
  const std::string default_type = cell.workpiece_types.empty() ? "" : cell.workpiece_types[0].name;

  // --- Trajectory: the plan's points (charts) and the sampled link poses (3D).
  const std::vector<PlanSegment> segs = ReadSegments(plan, kDof);
  double motion = 0;
  for (const auto& s : segs) motion += s.points.back().t() - s.points.front().t();
  double dt = 1.0 / std::max(options.sample_rate_hz, 1e-3);
  // Each segment adds up to two samples beyond the rate (its ends).
  const double budget = std::max(1.0, double(options.max_samples) - 2.0 * double(segs.size()));
  if (motion / dt > budget) dt = motion / budget;
  if (double(segs.size()) * 2 > options.max_samples) {
    Bad("segments", "the plan has " + std::to_string(segs.size()) + " segments; the viewer samples at most " +
                        std::to_string(options.max_samples / 2));
  }

  std::vector<float> pt_t, pt_q, pt_qd, s_t, s_q, s_pose;
  json jsegs = json::array();
  for (size_t k = 0; k < segs.size(); ++k) {
    const PlanSegment& s = segs[k];
    ViewSegment vs;
    vs.index = static_cast<int>(k);
    vs.from = s.from;
    vs.to = s.to;
    vs.holding = s.holding;
    vs.planner = s.planner;
    vs.kind = s.kind;
    vs.t0 = s.points.front().t();
    vs.t1 = s.points.back().t();
    vs.dwell_after_s = k + 1 < segs.size() ? std::max(0.0, segs[k + 1].points.front().t() - vs.t1) : 0.0;
    const int first_point = static_cast<int>(pt_t.size());
    for (const auto& p : s.points) {
      pt_t.push_back(static_cast<float>(p.t()));
      for (int j = 0; j < kDof; ++j) {
        pt_q.push_back(static_cast<float>(p.q(j)));
        pt_qd.push_back(p.qd_size() == kDof ? static_cast<float>(p.qd(j)) : 0.0f);
      }
    }
    vs.first_sample = static_cast<int>(out.samples.t.size());
    size_t cursor = 0;
    for (double t : SampleTimes(vs.t0, vs.t1, dt)) {
      // Ends are the plan's points themselves, not an interpolation.
      const kinematics::Joints q = t == vs.t0   ? PointJoints(s.points.front())
                                   : t == vs.t1 ? PointJoints(s.points.back())
                                                : JointsAt(s.points, t, &cursor);
      const auto frames = kinematics::LinkFrames(robot, q);
      out.samples.t.push_back(t);
      out.samples.q.push_back(q);
      out.samples.frames.push_back(frames);
      s_t.push_back(static_cast<float>(t));
      for (int j = 0; j < kDof; ++j) s_q.push_back(static_cast<float>(q[j]));
      for (const auto& f : frames) AppendPose(f, &s_pose);
    }
    vs.sample_count = static_cast<int>(out.samples.t.size()) - vs.first_sample;
    jsegs.push_back({{"index", vs.index},
                     {"from", vs.from},
                     {"to", vs.to},
                     {"kind", vs.kind},
                     {"holding", vs.holding.empty() ? json(nullptr) : json(vs.holding)},
                     {"planner", vs.planner},
                     {"t0", vs.t0},
                     {"t1", vs.t1},
                     {"dwell_after_s", vs.dwell_after_s},
                     {"first_point", first_point},
                     {"point_count", s.points.size()},
                     {"first_sample", vs.first_sample},
                     {"sample_count", vs.sample_count}});
    out.segments.push_back(std::move(vs));
  }
  doc["segments"] = std::move(jsegs);
  doc["points"] = {{"count", pt_t.size()},
                   {"t", Float32Base64(pt_t)},
                   {"q", Float32Base64(pt_q)},
                   {"qd", Float32Base64(pt_qd)}};
  doc["samples"] = {{"count", s_t.size()},
                    {"rate_hz", 1.0 / dt},
                    {"t", Float32Base64(s_t)},
                    {"q", Float32Base64(s_q)},
                    {"poses", Float32Base64(s_pose)}};  // per sample, per frame: x y z qx qy qz qw
  doc["duration_s"] = segs.empty() ? 0.0 : segs.back().points.back().t();

  // --- Workpieces: where they lie, when they are held, where they are left (C++ FK at release).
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
  doc["workpieces"] = std::move(wps);
  doc["meshes"] = meshes.Take();

  // Plan-level facts for the header.
  json facts = json::object();
  for (const char* key : {"motion_time_s", "sequence_motion_time_s"}) {
    if (plan.contains(key) && plan[key].is_number()) facts[key] = plan[key];
  }
  if (plan.contains("timing_ms") && plan["timing_ms"].is_object()) facts["timing_ms"] = plan["timing_ms"];
  if (plan.contains("sequencing") && plan["sequencing"].is_object()) facts["sequencing"] = plan["sequencing"];
  doc["plan"] = facts;
  return out;
}

}  // namespace cellplan::client::view
