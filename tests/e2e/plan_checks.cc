#include "tests/e2e/plan_checks.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <yaml-cpp/yaml.h>

#include "common/config/cell_file.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/robot_model.h"
#include "common/kinematics/robot_proto.h"
#include "tests/e2e/world_recheck.h"

namespace cellplan::e2e {
namespace {

using nlohmann::json;

Eigen::Isometry3d ToPose(const std::vector<double>& m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = m[4 * r + c];
  return T;
}

bool SamePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol) {
  return (a.translation() - b.translation()).norm() < tol &&
         (a.linear() - b.linear()).norm() < tol;
}

// Same position and same z axis: equal up to a rotation about the pose's own z (symmetry).
bool SameUpToZRotation(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol) {
  return (a.translation() - b.translation()).norm() < tol &&
         (a.linear().col(2) - b.linear().col(2)).norm() < tol;
}

std::vector<double> Vec(const json& j) { return j.get<std::vector<double>>(); }

}  // namespace

std::vector<std::string> CheckPlan(const json& plan, const PlanExpectations& expect) {
  std::vector<std::string> problems;
  auto fail = [&](const std::string& s) { problems.push_back(s); };
  try {
    if (plan.value("format", "") != "cellplan.plan/2") fail("format is not cellplan.plan/2");
    const std::string status = plan.at("status");
    const auto& robot_j = plan.at("robot");
    // The FK checks use the plan's robot: the cell file's when known (a URDF robot has no preset
    // name), else the preset the plan names; tcp offset and base pose as the plan states them.
    const std::string& robot_cell = expect.cell_file.empty() ? expect.robot_cell_file : expect.cell_file;
    kinematics::RobotModel robot =
        robot_cell.empty() ? kinematics::MakePresetRobot(robot_j.at("model").get<std::string>())
                           : kinematics::RobotFromProto(config::LoadCellFile(robot_cell).robot);
    robot.tcp_offset_z = robot_j.at("tcp_offset_z");
    robot.base = ToPose(Vec(robot_j.at("base_pose")));
    const std::vector<double> v_max = Vec(robot_j.at("v_max"));

    // Every workpiece exactly once, either planned or reported unreachable.
    const std::vector<std::string> order = plan.at("order");
    std::set<std::string> seen;
    for (const auto& id : order)
      if (!seen.insert(id).second) fail("workpiece " + id + " appears twice in order");
    std::set<std::string> unreachable;
    for (const auto& u : plan.at("unreachable")) {
      const std::string id = u.at("workpiece");
      if (u.value("reason", "").empty()) fail("unreachable " + id + " has no reason");
      if (seen.count(id)) fail("workpiece " + id + " is both planned and unreachable");
      unreachable.insert(id);
    }
    for (const auto& id : expect.workpiece_ids)
      if (!seen.count(id) && !unreachable.count(id)) fail("workpiece " + id + " silently dropped");
    if (seen.size() + unreachable.size() != expect.workpiece_ids.size())
      fail("order + unreachable do not match the task's workpieces");
    if (status != (unreachable.empty() ? "OK" : "PARTIAL")) fail("status " + status + " is wrong");

    // Precedence.
    for (const auto& [a, b] : expect.precedence) {
      const auto ia = std::find(order.begin(), order.end(), a);
      const auto ib = std::find(order.begin(), order.end(), b);
      if (ia != order.end() && ib != order.end() && ia > ib) fail(a + " must come before " + b);
    }

    // Picks: execution order, FK reproduces the poses, poses are the task's.
    const auto& picks = plan.at("picks");
    if (picks.size() != order.size()) fail("picks and order differ in length");
    std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> configs;
    for (size_t i = 0; i < picks.size() && i < order.size(); ++i) {
      const auto& p = picks[i];
      const std::string id = p.at("workpiece");
      if (id != order[i]) fail("picks[" + std::to_string(i) + "] is not order[" + std::to_string(i) + "]");
      for (const char* stage : {"grasp", "putaway"}) {
        const std::vector<double> q = Vec(p.at(std::string(stage) + "_config"));
        const Eigen::Isometry3d pose = ToPose(Vec(p.at(std::string(stage) + "_pose")));
        kinematics::Joints qj;
        for (int k = 0; k < 6; ++k) qj[k] = q.at(k);
        if (!SamePose(kinematics::ForwardKinematics(robot, qj), pose, 1e-5))
          fail("FK of " + id + " " + stage + " config misses its pose");
        const auto& known = std::string(stage) == "grasp" ? expect.grasp_poses : expect.putaway_poses;
        if (auto it = known.find(id); it != known.end()) {
          bool any = false;
          for (const auto& m : it->second) any |= SameUpToZRotation(ToPose(m), pose, 1e-6);
          if (!any) fail(id + " " + stage + " pose is none of the task's poses");
        }
        (std::string(stage) == "grasp" ? configs[id].first : configs[id].second) = q;
      }
    }

    // Segments: chained, timed, within speed limits. Format 2: every segment has a kind; a
    // transfer joins two picks (2N+1 of them), each pick's linear moves follow the transfer into
    // its grasp or put-down (approach, then retreat), from = to = that node.
    const auto& segments = plan.at("segments");
    // A piece whose every put-down failed is put back where it was picked, and reported
    // unreachable: one more transfer (to its grasp) and, without a retreat, the segment
    // "grasp:X -> grasp:X" holding X (planner "put-back"); with one, put_approach then put_retreat
    // at grasp:X.
    size_t put_backs = 0, transfers = 0;
    for (const auto& seg : segments) {
      const bool old_put_back = seg.value("planner", "") == "put-back";
      put_backs += old_put_back;
      if (seg.value("kind", "") == "put_approach" && seg.value("to", "").rfind("grasp:", 0) == 0)
        ++put_backs;
      transfers += seg.value("kind", "") == "transfer" && !old_put_back;
    }
    if (transfers != 2 * order.size() + 1 + put_backs)
      fail("expected 2N+1 transfers (plus one per put-back), got " + std::to_string(transfers));
    std::vector<double> expected_from = expect.start;
    double t_prev = 0.0;
    std::string prev_to = "start", prev_kind = "transfer";
    for (size_t s = 0; s < segments.size(); ++s) {
      const auto& seg = segments[s];
      const std::string tag = "segments[" + std::to_string(s) + "]";
      const std::string from = seg.at("from"), to = seg.at("to");
      const std::string kind = seg.value("kind", "");
      const bool linear = kind != "transfer";
      if (kind != "transfer" && kind != "grasp_approach" && kind != "grasp_retreat" &&
          kind != "put_approach" && kind != "put_retreat")
        fail(tag + " has no valid kind");
      if (from != prev_to) fail(tag + " starts at " + from + ", previous ended at " + prev_to);
      const bool at_grasp = to.rfind("grasp:", 0) == 0, at_put = to.rfind("putaway:", 0) == 0;
      const std::string id = at_grasp ? to.substr(6) : at_put ? to.substr(8) : "";
      // Kinds in order: approach right after the transfer into its node, retreat after the
      // approach (or the transfer); a put-back's put_approach after the grasp's retreat.
      if (linear) {
        if (from != to) fail(tag + " is a linear move between two nodes");
        const bool ok_order =
            (kind == "grasp_approach" && at_grasp && prev_kind == "transfer") ||
            (kind == "grasp_retreat" && at_grasp && (prev_kind == "transfer" || prev_kind == "grasp_approach")) ||
            (kind == "put_approach" && at_put && prev_kind == "transfer") ||
            (kind == "put_approach" && at_grasp && prev_kind == "grasp_retreat" && unreachable.count(id)) ||
            (kind == "put_retreat" && at_put && (prev_kind == "transfer" || prev_kind == "put_approach")) ||
            (kind == "put_retreat" && at_grasp && prev_kind == "put_approach");
        if (!ok_order) fail(tag + " " + kind + " at " + to + " after " + prev_kind + " is out of order");
      }
      prev_to = to;
      prev_kind = kind;
      // Where the segment must end: a node's configuration at the end of its approach, or of
      // the transfer into it when the approach is off.
      const bool next_is_approach =
          s + 1 < segments.size() && segments[s + 1].value("to", "") == to &&
          (segments[s + 1].value("kind", "") == "grasp_approach" ||
           segments[s + 1].value("kind", "") == "put_approach");
      std::vector<double> goal;
      const bool reaches_node = (kind == "transfer" && !next_is_approach) ||
                                kind == "grasp_approach" || kind == "put_approach";
      if (to == "end") goal = expect.end;
      else if (reaches_node && at_grasp && configs.count(id)) goal = configs[id].first;
      else if (reaches_node && at_put) goal = configs[id].second;
      const bool put_back = seg.value("planner", "") == "put-back";
      if (put_back) {
        if (from != to || seg.at("holding") != to.substr(6) || !unreachable.count(to.substr(6)))
          fail(tag + " is a put-back that does not return an unreachable piece to its grasp");
        goal = expected_from;  // it ends where it starts
      }
      const bool carrying = (kind == "transfer" && at_put) || put_back || kind == "grasp_retreat" ||
                            kind == "put_approach";
      if (carrying != !seg.at("holding").is_null()) fail(tag + " holding is wrong");
      if (carrying && !put_back && seg.at("holding") != id) fail(tag + " holds the wrong workpiece");
      const auto& pts = seg.at("points");
      if (pts.size() < 2) { fail(tag + " has fewer than 2 points"); continue; }
      auto near = [](const std::vector<double>& a, const std::vector<double>& b) {
        if (a.size() != b.size()) return false;
        for (size_t k = 0; k < a.size(); ++k) if (std::abs(a[k] - b[k]) > 1e-6) return false;
        return true;
      };
      if (!near(Vec(pts.front().at("q")), expected_from)) fail(tag + " does not start where the previous ended");
      if (!goal.empty() && !near(Vec(pts.back().at("q")), goal)) fail(tag + " does not end at " + to);
      expected_from = Vec(pts.back().at("q"));
      for (size_t k = 0; k < pts.size(); ++k) {
        const double t = pts[k].at("t");
        if (k == 0 && std::abs(t - t_prev) > 1e-9) fail(tag + " t does not run on across segments");
        if (k > 0 && !(t > t_prev)) { fail(tag + " t does not increase"); break; }
        t_prev = t;
        const std::vector<double> qd = Vec(pts[k].at("qd"));
        for (size_t j = 0; j < qd.size(); ++j)
          if (std::abs(qd[j]) > v_max[j] * (1 + 1e-6)) { fail(tag + " exceeds v_max"); break; }
      }
      if (linear) {
        // Straight within 1 mm: FK of every point (and of the midpoint between neighbours) from
        // the line between the first and the last; the Cartesian path is FK of the points.
        const auto tcp_of = [&](const std::vector<double>& q) {
          kinematics::Joints j;
          for (int k = 0; k < 6; ++k) j[k] = q.at(k);
          return Eigen::Vector3d(kinematics::ForwardKinematics(robot, j).translation());
        };
        const Eigen::Vector3d a = tcp_of(Vec(pts.front().at("q"))), b = tcp_of(Vec(pts.back().at("q")));
        const auto off_line = [&](const Eigen::Vector3d& p) {
          const double len2 = (b - a).squaredNorm();
          const double u = len2 > 0 ? std::clamp((p - a).dot(b - a) / len2, 0.0, 1.0) : 0.0;
          return (a + u * (b - a) - p).norm();
        };
        const auto& tcp = seg.at("tcp_path");
        if (tcp.size() != pts.size()) fail(tag + " tcp_path does not match its points");
        for (size_t k = 0; k < pts.size(); ++k) {
          const std::vector<double> q = Vec(pts[k].at("q"));
          if (off_line(tcp_of(q)) > 0.001) { fail(tag + " leaves its line by more than 1 mm"); break; }
          if (k > 0) {
            std::vector<double> mid = Vec(pts[k - 1].at("q"));
            for (size_t j = 0; j < mid.size(); ++j) mid[j] = 0.5 * (mid[j] + q[j]);
            if (off_line(tcp_of(mid)) > 0.001) { fail(tag + " leaves its line between points"); break; }
          }
          if (k < tcp.size()) {
            const Eigen::Isometry3d reported = ToPose(Vec(tcp[k]));
            if ((reported.translation() - tcp_of(q)).norm() > 1e-6) { fail(tag + " tcp_path is not FK of its points"); break; }
          }
        }
      }
    }
    if (std::abs(plan.at("motion_time_s").get<double>() - t_prev) > 1e-6)
      fail("motion_time_s is not the trajectory's last t");
    if (plan.at("sequence_motion_time_s").get<double>() > plan.at("motion_time_s").get<double>() + 1e-6)
      fail("planned motion is faster than the straight joint-space sequence");
    for (const char* k : {"ik", "sequencing", "path_planning", "first_segment", "total"})
      if (!plan.at("timing_ms").contains(k)) fail(std::string("timing_ms.") + k + " missing");
  } catch (const std::exception& e) {
    fail(std::string("plan.json is malformed: ") + e.what());
  }
  if (!expect.cell_file.empty()) {
    for (auto& p : CheckPlanWorld(plan, expect, expect.cell_file)) problems.push_back(std::move(p));
  }
  return problems;
}

PlanExpectations ExpectationsFromTextTask(const std::string& text) {
  PlanExpectations e;
  std::istringstream in(text);
  std::string line;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<double> row;
    double v;
    while (ls >> v) row.push_back(v);
    if (!row.empty()) rows.push_back(row);
  }
  e.start = rows.at(0);
  e.end = rows.at(1);
  for (size_t i = 2; i + 1 < rows.size(); i += 2) {
    const std::string id = "wp" + std::to_string((i - 2) / 2);
    e.workpiece_ids.push_back(id);
    e.grasp_poses[id] = {rows[i]};
    e.putaway_poses[id] = {rows[i + 1]};
  }
  return e;
}

PlanExpectations ExpectationsFromYamlTask(const std::string& text, const std::string& cell_file) {
  PlanExpectations e;
  const YAML::Node root = YAML::Load(text);
  e.start = root["start"].as<std::vector<double>>();
  e.end = root["end"].as<std::vector<double>>();
  for (const auto& wp : root["workpieces"]) {
    const std::string id = wp["id"].as<std::string>();
    e.workpiece_ids.push_back(id);
    for (const auto& g : wp["grasp_poses"]) e.grasp_poses[id].push_back(g.as<std::vector<double>>());
    for (const auto& g : wp["putaway_poses"]) e.putaway_poses[id].push_back(g.as<std::vector<double>>());
  }
  if (root["precedence"]) {
    for (const auto& p : root["precedence"]) {
      if (p.IsSequence()) e.precedence.emplace_back(p[0].as<std::string>(), p[1].as<std::string>());
      else e.precedence.emplace_back(p["before"].as<std::string>(), p["after"].as<std::string>());
    }
  }
  e.cell_file = cell_file;
  return e;
}

}  // namespace cellplan::e2e
