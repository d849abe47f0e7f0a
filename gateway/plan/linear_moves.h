#pragma once
// A pick's approach and retreat (issue #15), as the gateway sees them: the task's distances and
// direction resolved per workpiece (defaults, per-workpiece overrides, checks naming the field),
// the segments they become, and their fixed cost in the sequencer's problem. The IK service finds
// each candidate's approach start and retreat end (IkCandidate.approach_config / retreat_config);
// the pick graph reads them as the node's Entry and Exit.
#include <string>
#include <vector>

#include "cellplan/v1/gateway.pb.h"
#include "cellplan/v1/sequencing.pb.h"
#include "common/kinematics/robot_model.h"
#include "common/status/status.h"
#include "gateway/plan/pick_graph.h"

namespace cellplan::gateway::plan {

inline constexpr double kDefaultApproachM = 0.05;
inline constexpr double kDefaultRetreatM = 0.05;
inline constexpr double kDefaultLinearSpeed = 0.25;  // m/s
inline constexpr double kMaxLinearSpeed = 2.0;       // m/s

// Each workpiece's approach and retreat as the IK service gets them (all fields set; 0 = off),
// and the TCP speed of the linear moves. INVALID_ARGUMENT naming the field ("task.linear.approach",
// "task.workpieces[2].linear.retreat_direction", "task.linear_speed") for bad values.
Status ResolveLinearMoves(const cellplan::v1::Task& task,
                          std::vector<cellplan::v1::LinearMoves>* per_workpiece, double* speed);

// The task's TCP speed of the linear moves (checked by ResolveLinearMoves): 0 = the default.
inline double LinearSpeed(const cellplan::v1::Task& task) {
  return task.linear_speed() > 0 ? task.linear_speed() : kDefaultLinearSpeed;
}

// The kinds of the linear moves of node `n`, in execution order (none for the start and the end,
// or when the task turns them off): GRASP_APPROACH, GRASP_RETREAT or PUT_APPROACH, PUT_RETREAT.
std::vector<cellplan::v1::SegmentKind> LinearKinds(const PickGraph& graph, const NodeId& n);

// The linear segment of node `n` of `kind`: its start, goal and what is held.
void FillLinearSpec(const PickGraph& graph, const NodeId& n, cellplan::v1::SegmentKind kind,
                    double speed, cellplan::v1::SegmentSpec* spec);

// Segments of the moves path[0] -> path[1] -> ... (the first `moves` of them): each a transfer
// plus the linear moves of the node it arrives at.
uint32_t SegmentCount(const PickGraph& graph, const std::vector<NodeId>& path, size_t moves);

// Estimated time of the linear moves of `n` (the sequencer's fixed cost of the node): each at
// least the joint move between its ends and the line at the TCP speed.
double LinearCostS(const PickGraph& graph, const NodeId& n, const kinematics::RobotModel& robot,
                   double speed);

// Appends candidate `n` to a sequencer workpiece: its configuration, entry, exit and fixed cost.
void AddSeqCandidate(const PickGraph& graph, const NodeId& n, const kinematics::RobotModel& robot,
                     double speed, cellplan::v1::SeqWorkpiece* w);

// A timed segment run backwards (t' = T - t, velocities negated): a retreat as the way down
// of a put-back.
cellplan::v1::Segment Reversed(const cellplan::v1::Segment& s);

}  // namespace cellplan::gateway::plan
