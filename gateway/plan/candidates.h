#pragma once
// Candidate pruning: which of a workpiece's IK candidates the sequencer gets to choose from.
// Pure functions of the candidates, the start configuration and the robot's speed limits.
#include <google/protobuf/repeated_ptr_field.h>

#include "cellplan/v1/ik.pb.h"
#include "common/kinematics/robot_model.h"

namespace cellplan::gateway::plan {

struct CandidateLimits {
  int max_candidates = 16;        // 0 = all (OrchestratorOptions::max_candidates)
  bool same_turn_as_start = true;  // OrchestratorOptions::same_turn_as_start
};

// Joint-space motion time from `start` to `c` (missing joints read as 0).
double TimeFromStart(const cellplan::v1::JointConfig& c, const kinematics::Joints& start,
                     const kinematics::RobotModel& robot);

// Shoulder, elbow, wrist 1 and wrist 2 within half a turn of `start`; ties at exactly half a turn
// go to the principal value in (-pi, pi].
bool SameTurnAsStart(const cellplan::v1::JointConfig& c, const kinematics::Joints& start);

// Keeps the candidates of the start's turn (all, if none is), then at most `max_candidates`: the
// best of each branch first, then the nearest the start in motion time, grasps blocked by a tray
// neighbour after all free ones; in their original order.
void PruneCandidates(google::protobuf::RepeatedPtrField<cellplan::v1::IkCandidate>* cands,
                     const kinematics::Joints& start, const kinematics::RobotModel& robot,
                     const CandidateLimits& limits);

}  // namespace cellplan::gateway::plan
