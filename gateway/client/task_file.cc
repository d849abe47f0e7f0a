#include "gateway/client/task_file.h"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "common/status/status.h"
#include "gateway/pose_math.h"

namespace cellplan::client {
namespace {

using cellplan::v1::Task;

[[noreturn]] void Fail(const std::string& source, int line, const std::string& field,
                       const std::string& what) {
  std::string where = source + (line > 0 ? ", line " + std::to_string(line) : "");
  throw StatusError(Status{StatusCode::kInvalidArgument, where + ": " + what, field});
}

int LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

// Reads YAML with the source name and the field path at hand for every error.
class YamlReader {
 public:
  YamlReader(std::string source, Eigen::Matrix4d to_cell)
      : source_(std::move(source)), to_cell_(std::move(to_cell)) {}

  [[noreturn]] void Fail(const YAML::Node& n, const std::string& field,
                         const std::string& what) const {
    client::Fail(source_, LineOf(n), field, what);
  }

  double Number(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) Fail(n, field, "expected a number");
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      Fail(n, field, "'" + n.Scalar() + "' is not a number");
    }
    if (!std::isfinite(v)) Fail(n, field, "must be finite");
    return v;
  }

  std::string String(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) Fail(n, field, "expected a string");
    return n.Scalar();
  }

  std::vector<double> Numbers(const YAML::Node& n, const std::string& field, size_t count) const {
    if (!n.IsSequence()) Fail(n, field, "expected a list of " + std::to_string(count) + " numbers");
    if (n.size() != count)
      Fail(n, field, "expected " + std::to_string(count) + " numbers, got " +
                         std::to_string(n.size()));
    std::vector<double> out;
    for (size_t i = 0; i < n.size(); ++i)
      out.push_back(Number(n[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }

  // A direction of the file's frame in the cell frame.
  Eigen::Vector3d Direction(const Eigen::Vector3d& d) const {
    return to_cell_.topLeftCorner<3, 3>() * d;
  }

  void Joints(const YAML::Node& n, const std::string& field, cellplan::v1::JointConfig* q) const {
    for (double v : Numbers(n, field, 6)) q->add_q(v);
  }

  // 16 numbers row-major, 4 rows of 4, or {xyz: [x, y, z], rpy: [r, p, y]}.
  void Pose(const YAML::Node& n, const std::string& field, cellplan::v1::Pose* pose) const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    if (n.IsMap()) {
      CheckKeys(n, field, {"xyz", "rpy"});
      if (!n["xyz"]) Fail(n, field, "missing key 'xyz'");
      auto xyz = Numbers(n["xyz"], field + ".xyz", 3);
      std::vector<double> rpy{0, 0, 0};
      if (n["rpy"]) rpy = Numbers(n["rpy"], field + ".rpy", 3);
      m.block<3, 3>(0, 0) = posemath::RpyToMatrix(rpy[0], rpy[1], rpy[2]);
      m.block<3, 1>(0, 3) = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    } else if (n.IsSequence() && n.size() == 4 && n[0].IsSequence()) {
      for (int r = 0; r < 4; ++r) {
        auto row = Numbers(n[r], field + "[" + std::to_string(r) + "]", 4);
        for (int c = 0; c < 4; ++c) m(r, c) = row[c];
      }
    } else if (n.IsSequence()) {
      auto v = Numbers(n, field, 16);
      m = posemath::FromRowMajor(v.data());
    } else {
      Fail(n, field, "expected a pose: 16 numbers row-major, 4 rows of 4, or {xyz, rpy}");
    }
    std::string err = posemath::RigidError(m);
    if (!err.empty()) Fail(n, field, err);
    posemath::ToProto(to_cell_ * m, pose);
  }

  void Poses(const YAML::Node& n, const std::string& field,
             google::protobuf::RepeatedPtrField<cellplan::v1::Pose>* out) const {
    if (!n.IsSequence() || n.size() == 0) Fail(n, field, "expected a non-empty list of poses");
    // A single pose written directly (16 numbers or 4 rows) is accepted too.
    bool single = n[0].IsScalar() || (n.size() == 4 && n[0].IsSequence() && n[0].size() == 4 &&
                                      n[0][0].IsScalar());
    if (single) {
      Pose(n, field + "[0]", out->Add());
      return;
    }
    for (size_t i = 0; i < n.size(); ++i) Pose(n[i], field + "[" + std::to_string(i) + "]", out->Add());
  }

  void CheckKeys(const YAML::Node& n, const std::string& field,
                 const std::set<std::string>& allowed) const {
    for (auto it = n.begin(); it != n.end(); ++it) {
      std::string key = it->first.IsScalar() ? it->first.Scalar() : "?";
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        std::string f = field.empty() ? key : field + "." + key;
        client::Fail(source_, LineOf(it->first), f, "unknown key '" + key + "' (known: " + list + ")");
      }
    }
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
  Eigen::Matrix4d to_cell_;
};

Eigen::Matrix4d BaseToCell(const TaskContext& context) {
  return posemath::FromProto(context.robot.base_pose());
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, 0, "task", "cannot read the task file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Splits on tabs, spaces and commas; false if a token is not a number.
bool SplitNumbers(const std::string& line, std::vector<double>* out, std::string* bad) {
  out->clear();
  std::string token;
  std::istringstream ss(line);
  std::string norm = line;
  for (char& c : norm)
    if (c == ',' || c == '\t' || c == ';' || c == '\r') c = ' ';
  std::istringstream ts(norm);
  while (ts >> token) {
    errno = 0;
    char* end = nullptr;
    double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0' || errno == ERANGE) {
      *bad = token;
      return false;
    }
    out->push_back(v);
  }
  return true;
}

}  // namespace

bool LooksLikeTextTask(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    auto pos = line.find_first_not_of(" \t\r");
    if (pos == std::string::npos || line[pos] == '#') continue;
    std::vector<double> v;
    std::string bad;
    return SplitNumbers(line, &v, &bad) && !v.empty();
  }
  return false;
}

Task ParseTaskText(const std::string& text, const std::string& source, const TaskContext& context) {
  Task task;
  Eigen::Matrix4d to_cell = BaseToCell(context);
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  int record = 0;  // non-blank, non-comment lines seen
  while (std::getline(in, line)) {
    ++line_no;
    auto pos = line.find_first_not_of(" \t\r");
    if (pos == std::string::npos || line[pos] == '#') continue;
    std::string field;
    size_t expect = 16;
    int wp = -1;
    if (record == 0) {
      field = "start";
      expect = 6;
    } else if (record == 1) {
      field = "end";
      expect = 6;
    } else {
      wp = (record - 2) / 2;
      field = "workpieces[" + std::to_string(wp) + "]." +
              ((record - 2) % 2 == 0 ? "grasp_poses[0]" : "putaway_poses[0]");
    }
    std::vector<double> v;
    std::string bad;
    if (!SplitNumbers(line, &v, &bad)) Fail(source, line_no, field, "'" + bad + "' is not a number");
    if (v.size() != expect)
      Fail(source, line_no, field,
           "expected " + std::to_string(expect) + " numbers, got " + std::to_string(v.size()));
    for (size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        Fail(source, line_no, field + "[" + std::to_string(i) + "]", "must be finite");
    if (wp < 0) {
      auto* q = record == 0 ? task.mutable_start() : task.mutable_end();
      for (double x : v) q->add_q(x);
    } else {
      Eigen::Matrix4d m = posemath::FromRowMajor(v.data());
      std::string err = posemath::RigidError(m);
      if (!err.empty()) Fail(source, line_no, field, err);
      if ((record - 2) % 2 == 0) {
        auto* w = task.add_workpieces();
        w->set_id("wp" + std::to_string(wp));
        w->set_type(context.default_type);
        w->set_symmetry(1);
        posemath::ToProto(to_cell * m, w->add_grasp_poses());
      } else {
        posemath::ToProto(to_cell * m, task.mutable_workpieces(wp)->add_putaway_poses());
      }
    }
    ++record;
  }
  if (record < 1) Fail(source, line_no, "start", "missing the start configuration (line 1)");
  if (record < 2) Fail(source, line_no, "end", "missing the end configuration (line 2)");
  if ((record - 2) % 2 == 1)
    Fail(source, line_no, "workpieces[" + std::to_string((record - 2) / 2) + "].putaway_poses[0]",
         "the last workpiece has a grasp pose but no put-down pose line");
  return task;
}

namespace {

// approach / retreat (m, 0 = off) and retreat_direction (3 numbers in the file's frame) of a task
// or of one workpiece (`prefix` "" or "workpieces[2].").
void ReadLinear(const YamlReader& r, const YAML::Node& n, const std::string& prefix,
                cellplan::v1::LinearMoves* out) {
  for (const char* key : {"approach", "retreat"}) {
    const YAML::Node v = n[key];
    if (!v) continue;
    const double d = r.Number(v, prefix + key);
    if (d < 0 || d > 1) r.Fail(v, prefix + key, "must be a distance in metres, 0..1 (0 turns the move off)");
    std::string(key) == "approach" ? out->set_approach(d) : out->set_retreat(d);
  }
  if (const YAML::Node v = n["retreat_direction"]) {
    const std::vector<double> d = r.Numbers(v, prefix + "retreat_direction", 3);
    const Eigen::Vector3d dir = r.Direction(Eigen::Vector3d(d[0], d[1], d[2]));
    if (dir.norm() < 1e-9) r.Fail(v, prefix + "retreat_direction", "must not be the zero vector");
    for (int k = 0; k < 3; ++k) out->add_retreat_direction(dir[k]);
  }
}

}  // namespace

Task ParseTaskYaml(const std::string& text, const std::string& source, const TaskContext& context) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    Fail(source, e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) Fail(source, 1, "", "a task file must be a YAML mapping (start, end, workpieces)");

  // The frame is read first: it decides how every pose is mapped.
  Eigen::Matrix4d to_cell = Eigen::Matrix4d::Identity();
  if (root["frame"]) {
    std::string frame = root["frame"].IsScalar() ? root["frame"].Scalar() : "";
    if (frame == "base") to_cell = BaseToCell(context);
    else if (frame != "cell")
      Fail(source, LineOf(root["frame"]), "frame", "must be 'cell' or 'base'");
  }
  YamlReader r(source, to_cell);
  r.CheckKeys(root, "", {"frame", "start", "end", "workpieces", "precedence", "dwell",
                         "grasp_dwell_s", "putaway_dwell_s", "approach", "retreat",
                         "retreat_direction", "linear_speed"});
  Task task;
  for (const char* key : {"start", "end", "workpieces"})
    if (!root[key]) Fail(source, 1, key, std::string("missing key '") + key + "'");
  r.Joints(root["start"], "start", task.mutable_start());
  r.Joints(root["end"], "end", task.mutable_end());

  if (const auto d = root["dwell"]) {
    if (d.IsMap()) {
      r.CheckKeys(d, "dwell", {"grasp", "putaway"});
      if (d["grasp"]) task.set_grasp_dwell_s(r.Number(d["grasp"], "dwell.grasp"));
      if (d["putaway"]) task.set_putaway_dwell_s(r.Number(d["putaway"], "dwell.putaway"));
    } else {
      double v = r.Number(d, "dwell");
      task.set_grasp_dwell_s(v);
      task.set_putaway_dwell_s(v);
    }
  }
  if (root["grasp_dwell_s"]) task.set_grasp_dwell_s(r.Number(root["grasp_dwell_s"], "grasp_dwell_s"));
  if (root["putaway_dwell_s"])
    task.set_putaway_dwell_s(r.Number(root["putaway_dwell_s"], "putaway_dwell_s"));
  if (task.grasp_dwell_s() < 0) r.Fail(root, "grasp_dwell_s", "dwell must not be negative");
  if (task.putaway_dwell_s() < 0) r.Fail(root, "putaway_dwell_s", "dwell must not be negative");

  ReadLinear(r, root, "", task.mutable_linear());
  if (const auto v = root["linear_speed"]) {
    const double speed = r.Number(v, "linear_speed");
    if (speed <= 0 || speed > 2) r.Fail(v, "linear_speed", "must be a TCP speed in m/s, above 0 and at most 2");
    task.set_linear_speed(speed);
  }

  const YAML::Node wps = root["workpieces"];
  if (!wps.IsSequence()) r.Fail(wps, "workpieces", "expected a list of workpieces");
  std::set<std::string> ids;
  for (size_t i = 0; i < wps.size(); ++i) {
    const YAML::Node w = wps[i];
    std::string f = "workpieces[" + std::to_string(i) + "]";
    if (!w.IsMap()) r.Fail(w, f, "expected a mapping (id, grasp_poses, putaway_poses, ...)");
    r.CheckKeys(w, f, {"id", "type", "grasp_poses", "putaway_poses", "symmetry", "approach",
                       "retreat", "retreat_direction"});
    auto* out = task.add_workpieces();
    out->set_id(w["id"] ? r.String(w["id"], f + ".id") : "wp" + std::to_string(i));
    if (out->id().empty()) r.Fail(w["id"], f + ".id", "must not be empty");
    if (!ids.insert(out->id()).second)
      r.Fail(w["id"], f + ".id", "duplicate workpiece id '" + out->id() + "'");
    if (w["type"]) out->set_type(r.String(w["type"], f + ".type"));
    if (!w["grasp_poses"]) r.Fail(w, f + ".grasp_poses", "missing key 'grasp_poses'");
    if (!w["putaway_poses"]) r.Fail(w, f + ".putaway_poses", "missing key 'putaway_poses'");
    r.Poses(w["grasp_poses"], f + ".grasp_poses", out->mutable_grasp_poses());
    r.Poses(w["putaway_poses"], f + ".putaway_poses", out->mutable_putaway_poses());
    out->set_symmetry(1);
    if (w["symmetry"]) {
      double s = r.Number(w["symmetry"], f + ".symmetry");
      if (s < 1 || s > 360 || s != std::floor(s))
        r.Fail(w["symmetry"], f + ".symmetry", "must be a whole number 1..360");
      out->set_symmetry(static_cast<uint32_t>(s));
    }
    ReadLinear(r, w, f + ".", out->mutable_linear());
  }

  if (const auto p = root["precedence"]) {
    if (!p.IsSequence()) r.Fail(p, "precedence", "expected a list of [before, after] pairs");
    for (size_t i = 0; i < p.size(); ++i) {
      const YAML::Node e = p[i];
      std::string f = "precedence[" + std::to_string(i) + "]";
      std::string before, after;
      if (e.IsSequence() && e.size() == 2) {
        before = r.String(e[0], f + "[0]");
        after = r.String(e[1], f + "[1]");
      } else if (e.IsMap()) {
        r.CheckKeys(e, f, {"before", "after"});
        if (!e["before"] || !e["after"]) r.Fail(e, f, "needs both 'before' and 'after'");
        before = r.String(e["before"], f + ".before");
        after = r.String(e["after"], f + ".after");
      } else {
        r.Fail(e, f, "expected [before, after] or {before: ID, after: ID}");
      }
      if (!ids.count(before)) r.Fail(e, f, "unknown workpiece id '" + before + "'");
      if (!ids.count(after)) r.Fail(e, f, "unknown workpiece id '" + after + "'");
      if (before == after) r.Fail(e, f, "a workpiece cannot precede itself");
      auto* out = task.add_precedence();
      out->set_before(before);
      out->set_after(after);
    }
  }
  return task;
}

Task LoadTaskFile(const std::string& path, const TaskContext& context, TaskFormat format) {
  std::string text = ReadFile(path);
  if (format == TaskFormat::kAuto) {
    if (EndsWith(path, ".txt") || EndsWith(path, ".tsv")) format = TaskFormat::kText;
    else if (EndsWith(path, ".yaml") || EndsWith(path, ".yml")) format = TaskFormat::kYaml;
    else format = LooksLikeTextTask(text) ? TaskFormat::kText : TaskFormat::kYaml;
  }
  return format == TaskFormat::kText ? ParseTaskText(text, path, context)
                                     : ParseTaskYaml(text, path, context);
}

}  // namespace cellplan::client
