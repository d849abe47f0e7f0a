#include "gateway/plan/trajectory_stream.h"

#include <algorithm>
#include <cmath>

#include "common/motion/motion_time.h"
#include "gateway/plan/linear_moves.h"
#include "gateway/pose_math.h"

namespace cellplan::gateway::plan {

namespace pb = cellplan::v1;

TrajectoryStream::TrajectoryStream(const PickGraph& graph, const PlanInput& input,
                                   const EventSink& sink, Clock::time_point t_begin)
    : graph_(graph), input_(input), sink_(sink), t_begin_(t_begin) {}

void TrajectoryStream::Push(const std::string& from, const std::string& to,
                            const std::string& holding, pb::SegmentKind kind,
                            const pb::Segment& planned, uint32_t count, double hold) {
  pb::PlanEvent event;
  auto* out = event.mutable_segment();
  out->set_index(emitted_);
  out->set_count(count);
  out->set_from(from);
  out->set_to(to);
  out->set_holding(holding);
  out->set_kind(kind);
  pb::Segment* seg = out->mutable_segment();
  *seg = planned;
  seg->set_index(emitted_);
  seg->clear_points();
  seg->clear_tcp_path();
  if (hold > 0 && planned.points_size() > 0) {
    auto* p = seg->add_points();
    p->set_t(t_);
    *p->mutable_q() = planned.points(0).q();
    p->mutable_qd()->Resize(planned.points(0).q_size(), 0.0);
    p->mutable_qdd()->Resize(planned.points(0).q_size(), 0.0);
    // The TCP path stays aligned with the points.
    if (planned.tcp_path_size() > 0) *seg->add_tcp_path() = planned.tcp_path(0);
  }
  double last = 0;
  for (const auto& p : planned.points()) {
    auto* q = seg->add_points();
    *q = p;
    q->set_t(t_ + hold + p.t());
    last = p.t();
  }
  for (const auto& pose : planned.tcp_path()) *seg->add_tcp_path() = pose;
  seg->set_duration_s(hold + last);
  t_ += hold + last;
  if (kind != pb::SEGMENT_KIND_TRANSFER) linear_s_ += last;
  if (emitted_ == 0) first_segment_ms_ = MsBetween(t_begin_, Clock::now());
  ++emitted_;
  sink_(event);
}

void TrajectoryStream::Emit(const NodeId& from, const NodeId& to, const pb::Segment& planned,
                            uint32_t count, double hold_s) {
  const pb::Task& task = graph_.task();
  const bool put_back = from == to;
  const std::string holding =
      (to.kind == pb::SeqNode::PUTAWAY || put_back) ? graph_.Id(to.workpiece) : std::string();
  // The dwell at a grasp or put-down is a hold at the start of the next move, so that t runs
  // on without gaps and motion_time_s covers it.
  const bool after_put_back = put_back_at_ && *put_back_at_ == from;
  const double hold = hold_s >= 0                         ? hold_s
                      : after_put_back                    ? 0.0  // held during the put-back
                      : from.kind == pb::SeqNode::GRASP   ? task.grasp_dwell_s()
                      : from.kind == pb::SeqNode::PUTAWAY ? task.putaway_dwell_s()
                                                          : 0.0;
  put_back_at_.reset();
  if (put_back) put_back_at_ = from;
  if (to.kind == pb::SeqNode::PUTAWAY) {
    RecordPick(from, to);
    done_.insert(to.workpiece);
    holding_wp_ = -1;
  } else if (to.kind == pb::SeqNode::GRASP && !put_back) {
    holding_wp_ = to.workpiece;
  }
  Push(graph_.Label(from), graph_.Label(to), holding, pb::SEGMENT_KIND_TRANSFER, planned, count,
       hold);
}

void TrajectoryStream::Emit(const NodeId& from, const NodeId& to, const SegmentResult& planned,
                            uint32_t count) {
  const pb::Task& task = graph_.task();
  const auto has_retreat = [&](const NodeId& n) {
    for (pb::SegmentKind k : LinearKinds(graph_, n))
      if (k == pb::SEGMENT_KIND_GRASP_RETREAT || k == pb::SEGMENT_KIND_PUT_RETREAT) return true;
    return false;
  };
  // The dwell of `from` was the hold at the start of its retreat.
  Emit(from, to, planned.segment, count, has_retreat(from) ? 0.0 : -1.0);
  const std::string label = graph_.Label(to);
  for (const LinearPiece& p : planned.linear) {
    const bool held = p.kind == pb::SEGMENT_KIND_GRASP_RETREAT || p.kind == pb::SEGMENT_KIND_PUT_APPROACH;
    const double hold = p.kind == pb::SEGMENT_KIND_GRASP_RETREAT ? task.grasp_dwell_s()
                        : p.kind == pb::SEGMENT_KIND_PUT_RETREAT ? task.putaway_dwell_s()
                                                                 : 0.0;
    Push(label, label, held ? graph_.Id(to.workpiece) : std::string(), p.kind, p.segment, count,
         hold);
  }
}

void TrajectoryStream::PutBack(const NodeId& at, const std::string& why,
                               const pb::Segment* retreat) {
  const int k = holding_wp_;
  const pb::Task& task = graph_.task();
  if (retreat) {
    const std::string label = graph_.Label(at);
    Push(label, label, graph_.Id(at.workpiece), pb::SEGMENT_KIND_PUT_APPROACH, Reversed(*retreat),
         emitted_ + 2, 0.0);
    Push(label, label, "", pb::SEGMENT_KIND_PUT_RETREAT, *retreat, emitted_ + 1,
         task.putaway_dwell_s());
    put_back_at_ = at;
    holding_wp_ = -1;
    Drop(k, why);
    return;
  }
  const pb::JointConfig& q = graph_.Config(at);
  pb::Segment planned;
  planned.set_planner("put-back");
  const double hold = task.grasp_dwell_s() + task.putaway_dwell_s();
  for (double t : {0.0, std::max(hold, kMinPutBackS)}) {
    auto* p = planned.add_points();
    p->set_t(t);
    *p->mutable_q() = q.q();
    p->mutable_qd()->Resize(q.q_size(), 0.0);
    p->mutable_qdd()->Resize(q.q_size(), 0.0);
  }
  Emit(at, at, planned, emitted_ + 1, /*hold_s=*/0.0);
  holding_wp_ = -1;
  Drop(k, why);
}

void TrajectoryStream::Drop(int wp, const std::string& why) {
  if (!dropped_.insert(wp).second) return;
  auto* u = unreachable_.Add();
  u->set_workpiece(graph_.Id(wp));
  u->set_reason(why);
}

double TrajectoryStream::SequenceTime() const {
  double t = 0;
  kinematics::Joints prev = input_.start;
  const auto move = [&](const pb::JointConfig& c) {
    kinematics::Joints q;
    for (int j = 0; j < kinematics::kDof; ++j) q[j] = c.q(j);
    t += motion::MoveTime(prev, q, input_.robot.v_max, input_.robot.a_max);
    prev = q;
  };
  const pb::Task& task = graph_.task();
  for (const auto& p : picks_) {
    move(p.grasp_config());
    t += task.grasp_dwell_s();
    move(p.putaway_config());
    t += task.putaway_dwell_s();
  }
  move(task.end());
  return t;
}

void TrajectoryStream::RecordPick(const NodeId& grasp, const NodeId& putaway) {
  pb::PlanPick pick;
  const auto& w = graph_.task().workpieces(grasp.workpiece);
  pick.set_workpiece(w.id());
  const auto pose = [&](const pb::IkCandidate& c, const auto& poses, pb::Pose* out) {
    const uint32_t sym = std::max<uint32_t>(1, w.symmetry());
    const int idx = std::min<int>(c.pose_index(), poses.size() - 1);
    const Eigen::Matrix4d m = posemath::FromProto(poses[idx]) *
                              posemath::RotZ(2 * M_PI * (c.symmetry_step() % sym) / sym);
    posemath::ToProto(m, out);
  };
  const auto& gc = graph_.Candidate(grasp);
  const auto& pc = graph_.Candidate(putaway);
  pose(gc, w.grasp_poses(), pick.mutable_grasp_pose());
  pose(pc, w.putaway_poses(), pick.mutable_putaway_pose());
  *pick.mutable_grasp_config() = gc.config();
  *pick.mutable_putaway_config() = pc.config();
  picks_.push_back(std::move(pick));
}

void TrajectoryStream::EmitSummary(SummaryInputs in) {
  pb::PlanEvent event;
  auto* s = event.mutable_summary();
  s->set_status(unreachable_.empty() ? pb::PLAN_OK : pb::PLAN_PARTIAL);
  for (const auto& p : picks_) s->add_order(p.workpiece());
  s->set_motion_time_s(t_);
  s->set_linear_motion_s(linear_s_);
  s->set_sequence_motion_time_s(SequenceTime());
  *s->mutable_unreachable() = unreachable_;
  if (emitted_ > 0) in.timing.set_first_segment_ms(first_segment_ms_);
  in.timing.set_sequencing_ms(in.sequencer.ms);
  in.timing.set_total_ms(MsBetween(t_begin_, Clock::now()));
  *s->mutable_timing() = in.timing;
  s->set_solver(in.sequencer.solver);
  s->set_proven_optimal(in.sequencer.proven_optimal);
  s->set_resequence_rounds(in.resequence_rounds);
  s->set_connectivity_rounds(in.connectivity_rounds);
  for (auto& r : in.improve_rounds) *s->add_improve_rounds() = std::move(r);
  s->set_improve_stopped(in.improve_stopped);
  for (const auto& p : picks_) *s->add_picks() = p;
  sink_(event);
}

}  // namespace cellplan::gateway::plan
