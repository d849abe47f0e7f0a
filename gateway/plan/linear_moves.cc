#include "gateway/plan/linear_moves.h"

#include <algorithm>
#include <cmath>

#include "common/kinematics/forward_kinematics.h"
#include "common/motion/motion_time.h"

namespace cellplan::gateway::plan {

namespace pb = cellplan::v1;

namespace {

Status ReadMoves(const pb::LinearMoves& m, const std::string& field, pb::LinearMoves* out) {
  for (const bool approach : {true, false}) {
    const bool has = approach ? m.has_approach() : m.has_retreat();
    if (!has) continue;
    const double d = approach ? m.approach() : m.retreat();
    const std::string f = field + (approach ? ".approach" : ".retreat");
    if (!std::isfinite(d) || d < 0 || d > 1)
      return InvalidArgument(f, "must be a distance in metres, 0..1 (0 turns the move off)");
    approach ? out->set_approach(d) : out->set_retreat(d);
  }
  if (m.retreat_direction_size() > 0) {
    const std::string f = field + ".retreat_direction";
    if (m.retreat_direction_size() != 3) return InvalidArgument(f, "must be 3 numbers (x, y, z)");
    const Eigen::Vector3d d(m.retreat_direction(0), m.retreat_direction(1), m.retreat_direction(2));
    if (!d.allFinite() || d.norm() < 1e-9) return InvalidArgument(f, "must be finite and non-zero");
    out->clear_retreat_direction();
    for (int k = 0; k < 3; ++k) out->add_retreat_direction(d.normalized()[k]);
  }
  return Status::Ok();
}

kinematics::Joints ToJoints(const pb::JointConfig& c) {
  kinematics::Joints q = kinematics::Joints::Zero();
  for (int j = 0; j < kinematics::kDof && j < c.q_size(); ++j) q[j] = c.q(j);
  return q;
}

}  // namespace

Status ResolveLinearMoves(const pb::Task& task, std::vector<pb::LinearMoves>* per_workpiece,
                          double* speed) {
  const double v = task.linear_speed();
  if (!std::isfinite(v) || v < 0 || v > kMaxLinearSpeed)
    return InvalidArgument("task.linear_speed", "must be a TCP speed in m/s, 0..2 (0 = default 0.25)");
  *speed = v > 0 ? v : kDefaultLinearSpeed;
  pb::LinearMoves base;
  base.set_approach(kDefaultApproachM);
  base.set_retreat(kDefaultRetreatM);
  for (double c : {0.0, 0.0, 1.0}) base.add_retreat_direction(c);
  if (Status s = ReadMoves(task.linear(), "task.linear", &base); !s.ok()) return s;
  per_workpiece->clear();
  for (int i = 0; i < task.workpieces_size(); ++i) {
    pb::LinearMoves m = base;
    const std::string f = "task.workpieces[" + std::to_string(i) + "].linear";
    if (Status s = ReadMoves(task.workpieces(i).linear(), f, &m); !s.ok()) return s;
    per_workpiece->push_back(std::move(m));
  }
  return Status::Ok();
}

std::vector<pb::SegmentKind> LinearKinds(const PickGraph& graph, const NodeId& n) {
  std::vector<pb::SegmentKind> out;
  if (!n.IsCandidate()) return out;
  const pb::IkCandidate& c = graph.Candidate(n);
  const bool grasp = n.kind == pb::SeqNode::GRASP;
  if (c.has_approach_config())
    out.push_back(grasp ? pb::SEGMENT_KIND_GRASP_APPROACH : pb::SEGMENT_KIND_PUT_APPROACH);
  if (c.has_retreat_config())
    out.push_back(grasp ? pb::SEGMENT_KIND_GRASP_RETREAT : pb::SEGMENT_KIND_PUT_RETREAT);
  return out;
}

void FillLinearSpec(const PickGraph& graph, const NodeId& n, pb::SegmentKind kind, double speed,
                    pb::SegmentSpec* spec) {
  const bool approach = kind == pb::SEGMENT_KIND_GRASP_APPROACH || kind == pb::SEGMENT_KIND_PUT_APPROACH;
  *spec->mutable_start() = approach ? graph.Entry(n) : graph.Config(n);
  *spec->mutable_goal() = approach ? graph.Config(n) : graph.Exit(n);
  // Held on the way up from a grasp and on the way down to a put-down.
  if (kind == pb::SEGMENT_KIND_GRASP_RETREAT || kind == pb::SEGMENT_KIND_PUT_APPROACH)
    spec->set_holding(graph.Type(n.workpiece));
  spec->set_kind(kind);
  spec->set_linear_speed(speed);
}

uint32_t SegmentCount(const PickGraph& graph, const std::vector<NodeId>& path, size_t moves) {
  uint32_t count = 0;
  for (size_t k = 0; k < moves && k + 1 < path.size(); ++k)
    count += 1 + static_cast<uint32_t>(LinearKinds(graph, path[k + 1]).size());
  return count;
}

double LinearCostS(const PickGraph& graph, const NodeId& n, const kinematics::RobotModel& robot,
                   double speed) {
  if (!n.IsCandidate()) return 0;
  const kinematics::Joints q = ToJoints(graph.Config(n));
  double total = 0;
  for (const pb::JointConfig* end : {&graph.Entry(n), &graph.Exit(n)}) {
    const kinematics::Joints e = ToJoints(*end);
    const double line = (kinematics::ForwardKinematics(robot, e).translation() -
                         kinematics::ForwardKinematics(robot, q).translation()).norm();
    total += std::max(motion::MoveTime(q, e, robot.v_max, robot.a_max), line / speed);
  }
  return total;
}

void AddSeqCandidate(const PickGraph& graph, const NodeId& n, const kinematics::RobotModel& robot,
                     double speed, pb::SeqWorkpiece* w) {
  const bool grasp = n.kind == pb::SeqNode::GRASP;
  *(grasp ? w->add_grasp() : w->add_putaway()) = graph.Config(n);
  *(grasp ? w->add_grasp_entry() : w->add_putaway_entry()) = graph.Entry(n);
  *(grasp ? w->add_grasp_exit() : w->add_putaway_exit()) = graph.Exit(n);
  const double fixed = LinearCostS(graph, n, robot, speed);
  if (grasp) w->add_grasp_fixed_s(fixed);
  else w->add_putaway_fixed_s(fixed);
}

pb::Segment Reversed(const pb::Segment& s) {
  pb::Segment out = s;
  out.clear_points();
  out.clear_waypoints();
  out.clear_tcp_path();
  const double t_end = s.points_size() > 0 ? s.points(s.points_size() - 1).t() : 0.0;
  for (int i = s.points_size() - 1; i >= 0; --i) {
    pb::TrajectoryPoint p = s.points(i);
    p.set_t(t_end - p.t());
    for (int j = 0; j < p.qd_size(); ++j) p.set_qd(j, -p.qd(j));
    *out.add_points() = std::move(p);
  }
  for (int i = s.waypoints_size() - 1; i >= 0; --i) *out.add_waypoints() = s.waypoints(i);
  for (int i = s.tcp_path_size() - 1; i >= 0; --i) *out.add_tcp_path() = s.tcp_path(i);
  return out;
}

}  // namespace cellplan::gateway::plan
