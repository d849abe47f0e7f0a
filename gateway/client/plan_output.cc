#include "gateway/client/plan_output.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "common/status/status.h"

namespace cellplan::client {
namespace {

using nlohmann::json;

template <class R>
json Numbers(const R& values) {
  json a = json::array();
  for (double v : values) a.push_back(v);
  return a;
}

json NullableHolding(const std::string& holding) {
  return holding.empty() ? json(nullptr) : json(holding);
}

void AppendNumber(std::string* out, double v) {
  char buf[32];
  if (std::abs(v) < 5e-16) v = 0;
  std::snprintf(buf, sizeof buf, "%.6f", v);
  *out += buf;
}

std::string ScriptList(const std::vector<double>& q) {
  std::string s = "[";
  for (size_t i = 0; i < q.size(); ++i) {
    if (i) s += ", ";
    AppendNumber(&s, q[i]);
  }
  return s + "]";
}

std::vector<double> Vec(const google::protobuf::RepeatedField<double>& f) {
  return std::vector<double>(f.begin(), f.end());
}

// The gripper action due before segment k: at a grasp or put-down pose, before the first move
// that leaves it (its retreat, or the next transfer when the retreat is off).
const char* GripperBefore(const CollectedPlan& plan, size_t k) {
  using cellplan::v1::SegmentKind;
  const auto& cur = plan.segments[k];
  const auto& prev = plan.segments[k - 1];
  if (cur.kind() == cellplan::v1::SEGMENT_KIND_GRASP_RETREAT) return "close";
  if (cur.kind() == cellplan::v1::SEGMENT_KIND_PUT_RETREAT) return "open";
  if (cur.kind() != cellplan::v1::SEGMENT_KIND_TRANSFER) return nullptr;
  switch (prev.kind()) {
    case cellplan::v1::SEGMENT_KIND_GRASP_APPROACH: return "close";
    case cellplan::v1::SEGMENT_KIND_PUT_APPROACH: return "open";
    case cellplan::v1::SEGMENT_KIND_TRANSFER: break;
    default: return nullptr;  // done before the retreat
  }
  // A put-back (grasp:ID -> grasp:ID, holding ID: its carry move had no path) ends with the
  // workpiece released where it was picked.
  if (!prev.holding().empty() && prev.from() == prev.to()) return "open";
  if (prev.to().rfind("grasp:", 0) == 0) return "close";
  if (prev.to().rfind("putaway:", 0) == 0) return "open";
  return nullptr;
}

}  // namespace

std::string KindName(cellplan::v1::SegmentKind kind) {
  switch (kind) {
    case cellplan::v1::SEGMENT_KIND_GRASP_APPROACH: return "grasp_approach";
    case cellplan::v1::SEGMENT_KIND_GRASP_RETREAT: return "grasp_retreat";
    case cellplan::v1::SEGMENT_KIND_PUT_APPROACH: return "put_approach";
    case cellplan::v1::SEGMENT_KIND_PUT_RETREAT: return "put_retreat";
    default: return "transfer";
  }
}

std::vector<double> InterpolateTrajectory(const cellplan::v1::TrajectoryPoint& a,
                                const cellplan::v1::TrajectoryPoint& b, double t) {
  const double h = b.t() - a.t();
  std::vector<double> q(a.q_size());
  const double s = h > 0 ? std::clamp((t - a.t()) / h, 0.0, 1.0) : 1.0;
  const bool hermite = a.qd_size() == a.q_size() && b.qd_size() == b.q_size();
  for (int j = 0; j < a.q_size(); ++j) {
    if (hermite) {
      double s2 = s * s, s3 = s2 * s;
      q[j] = (2 * s3 - 3 * s2 + 1) * a.q(j) + (s3 - 2 * s2 + s) * h * a.qd(j) +
             (-2 * s3 + 3 * s2) * b.q(j) + (s3 - s2) * h * b.qd(j);
    } else {
      q[j] = a.q(j) + s * (b.q(j) - a.q(j));
    }
  }
  return q;
}

void CollectedPlan::Add(const cellplan::v1::PlanEvent& event) {
  switch (event.event_case()) {
    case cellplan::v1::PlanEvent::kAccepted: workpieces = event.accepted().workpieces(); break;
    case cellplan::v1::PlanEvent::kIkDone: ik.push_back(event.ik_done().workpiece()); break;
    case cellplan::v1::PlanEvent::kSequence: sequences.push_back(event.sequence()); break;
    case cellplan::v1::PlanEvent::kSegment:
      if (event.segment().index() != segments.size())
        throw StatusError({StatusCode::kDataLoss,
                           "segment " + std::to_string(event.segment().index()) +
                               " arrived where segment " + std::to_string(segments.size()) +
                               " was expected",
                           "segment.index"});
      segments.push_back(event.segment());
      break;
    case cellplan::v1::PlanEvent::kSummary:
      summary = event.summary();
      has_summary = true;
      break;
    default: break;
  }
}

json PlanToJson(const CollectedPlan& plan, const RobotInfo& robot) {
  const auto& s = plan.summary;
  json j;
  j["format"] = "cellplan.plan/2";
  j["status"] = s.status() == cellplan::v1::PLAN_PARTIAL ? "PARTIAL" : "OK";
  j["robot"] = {{"model", robot.model},        {"joint_names", robot.joint_names},
                {"v_max", robot.v_max},        {"a_max", robot.a_max},
                {"tcp_offset_z", robot.tcp_offset_z}, {"base_pose", robot.base_pose}};
  j["order"] = json::array();
  for (const auto& id : s.order()) j["order"].push_back(id);
  j["picks"] = json::array();
  for (const auto& p : s.picks()) {
    j["picks"].push_back({{"workpiece", p.workpiece()},
                          {"grasp_pose", Numbers(p.grasp_pose().m())},
                          {"putaway_pose", Numbers(p.putaway_pose().m())},
                          {"grasp_config", Numbers(p.grasp_config().q())},
                          {"putaway_config", Numbers(p.putaway_config().q())}});
  }
  j["segments"] = json::array();
  for (const auto& seg : plan.segments) {
    json points = json::array();
    for (const auto& pt : seg.segment().points())
      points.push_back({{"t", pt.t()}, {"q", Numbers(pt.q())}, {"qd", Numbers(pt.qd())}});
    json out = {{"kind", KindName(seg.kind())},
                {"from", seg.from()},
                {"to", seg.to()},
                {"holding", NullableHolding(seg.holding())},
                {"planner", seg.segment().planner()},
                {"points", std::move(points)},
                {"duration_s", seg.segment().duration_s()}};
    if (seg.kind() != cellplan::v1::SEGMENT_KIND_TRANSFER) {
      // The Cartesian path: the TCP pose (cell frame, 16 numbers row-major) at each point.
      json tcp = json::array();
      for (const auto& pose : seg.segment().tcp_path()) tcp.push_back(Numbers(pose.m()));
      out["tcp_path"] = std::move(tcp);
      out["max_line_deviation_m"] = seg.segment().max_line_deviation_m();
    }
    j["segments"].push_back(std::move(out));
  }
  j["motion_time_s"] = s.motion_time_s();
  j["linear_motion_s"] = s.linear_motion_s();
  j["sequence_motion_time_s"] = s.sequence_motion_time_s();
  j["unreachable"] = json::array();
  for (const auto& u : s.unreachable())
    j["unreachable"].push_back({{"workpiece", u.workpiece()}, {"reason", u.reason()}});
  j["timing_ms"] = {{"ik", s.timing().ik_ms()},
                    {"sequencing", s.timing().sequencing_ms()},
                    {"path_planning", s.timing().path_planning_ms()},
                    {"first_segment", s.timing().first_segment_ms()},
                    {"total", s.timing().total_ms()}};
  j["sequencing"] = {{"solver", s.solver()}, {"proven_optimal", s.proven_optimal()},
                     {"resequence_rounds", s.resequence_rounds()},
                     {"connectivity_rounds", s.connectivity_rounds()}};
  return j;
}

std::string PlanJsonText(const CollectedPlan& plan, const RobotInfo& robot) {
  return PlanToJson(plan, robot).dump(2) + "\n";
}

std::string PlanToUrScript(const CollectedPlan& plan, const UrScriptOptions& o) {
  std::string out;
  out += "# cellplan URScript program: " + std::to_string(plan.segments.size()) +
         " segments, motion time ";
  AppendNumber(&out, plan.summary.motion_time_s());
  out += " s.\n# The trajectory is streamed with servoj at the planned timing (servo period ";
  AppendNumber(&out, o.servo_dt);
  out += " s).\n";
  if (o.movel) {
    out += "# Linear moves (approach / retreat) are movel to the planned pose (the controller's TCP\n"
           "# must be the plan's tcp_offset_z): the controller times them, so the timing DIFFERS\n"
           "# from the plan's from the first linear move on.\n";
  }
  out += "# Gripper actions are HOOK functions below: replace their bodies for your gripper.\n";
  out += "def cellplan_program():\n";
  out += "  # ===== HOOK: gripper close (called on arrival at every grasp configuration) =====\n";
  out += "  def cellplan_gripper_close():\n";
  out += "    textmsg(\"cellplan: gripper close\")\n";
  out += "    # e.g. set_tool_digital_out(0, True)\n";
  out += "  end\n";
  out += "  # ===== HOOK: gripper open (called at the start and at every put-down) =====\n";
  out += "  def cellplan_gripper_open():\n";
  out += "    textmsg(\"cellplan: gripper open\")\n";
  out += "    # e.g. set_tool_digital_out(0, False)\n";
  out += "  end\n";
  if (plan.segments.empty()) {
    out += "  textmsg(\"cellplan: empty plan\")\nend\ncellplan_program()\n";
    return out;
  }
  const auto& first = plan.segments.front().segment();
  std::vector<double> q0 = first.points_size() > 0 ? Vec(first.points(0).q())
                           : first.waypoints_size() > 0 ? Vec(first.waypoints(0).q())
                                                         : std::vector<double>{};
  if (!q0.empty()) {
    out += "  # to the start configuration\n  movej(" + ScriptList(q0) + ", a=";
    AppendNumber(&out, o.approach_accel);
    out += ", v=";
    AppendNumber(&out, o.approach_speed);
    out += ")\n";
  }
  out += "  cellplan_gripper_open()\n";
  std::string servo_tail = ", t=";
  AppendNumber(&servo_tail, o.servo_dt);
  servo_tail += ", lookahead_time=";
  AppendNumber(&servo_tail, o.lookahead_time);
  servo_tail += ", gain=";
  AppendNumber(&servo_tail, o.gain);
  servo_tail += ")\n";
  const int settle = static_cast<int>(std::ceil(o.lookahead_time / o.servo_dt));

  double last_end_t = 0;
  for (size_t k = 0; k < plan.segments.size(); ++k) {
    const auto& sp = plan.segments[k];
    const auto& seg = sp.segment();
    if (seg.points_size() == 0) continue;
    const double t0 = seg.points(0).t(), t1 = seg.points(seg.points_size() - 1).t();
    if (k > 0) {
      // Dwell between segments: the gripper acts, then waits out what the plan left for it.
      // A put-back (grasp:ID -> grasp:ID, holding ID: its carry move had no path) ends with the
      // workpiece released where it was picked.
      if (const char* action = GripperBefore(plan, k))
        out += std::string("  cellplan_gripper_") + action + "()\n";
      if (t0 - last_end_t > 1e-6) {
        out += "  sleep(";
        AppendNumber(&out, t0 - last_end_t);
        out += ")\n";
      }
    }
    const bool linear = sp.kind() != cellplan::v1::SEGMENT_KIND_TRANSFER;
    out += "  # segment " + std::to_string(sp.index()) + (linear ? " " + KindName(sp.kind()) : "") + ": " +
           sp.from() + " -> " + sp.to() +
           (sp.holding().empty() ? "" : " holding " + sp.holding()) + " (" + seg.planner() + ", ";
    AppendNumber(&out, seg.duration_s());
    out += " s)\n";
    if (o.movel && linear) {
      // The controller times the line itself: the plan's timing no longer holds after it.
      out += "  movel(get_forward_kin(" + ScriptList(Vec(seg.points(seg.points_size() - 1).q())) +
             "), a=";
      AppendNumber(&out, o.movel_accel);
      out += ", v=";
      AppendNumber(&out, o.movel_speed);
      out += ")\n";
      last_end_t = t1;
      continue;
    }
    int p = 0;
    for (double t = t0 + o.servo_dt; t < t1 + 1e-9; t += o.servo_dt) {
      while (p + 2 < seg.points_size() && seg.points(p + 1).t() < t) ++p;
      const int b = std::min(p + 1, seg.points_size() - 1);
      out += "  servoj(" + ScriptList(InterpolateTrajectory(seg.points(p), seg.points(b), t)) + servo_tail;
    }
    // Hold the final configuration through the lookahead so the arm comes to rest on it.
    const auto qf = Vec(seg.points(seg.points_size() - 1).q());
    for (int i = 0; i < settle; ++i) out += "  servoj(" + ScriptList(qf) + servo_tail;
    out += "  stopj(2.0)\n";
    last_end_t = t1;
  }
  out += "  textmsg(\"cellplan: done\")\nend\ncellplan_program()\n";
  return out;
}

}  // namespace cellplan::client
