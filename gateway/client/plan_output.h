#pragma once
// What `cellplan plan` makes of the gateway's event stream: the collected plan, plan.json
// ("cellplan.plan/2", gateway/client/PLAN_FORMAT.md) and a URScript program.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "cellplan/v1/gateway.pb.h"

namespace cellplan::client {

// The robot as plan.json describes it; limits resolved (preset defaults filled in) by the caller.
struct RobotInfo {
  std::string model;
  std::vector<std::string> joint_names;
  std::vector<double> v_max, a_max;
  double tcp_offset_z = 0;
  std::vector<double> base_pose;  // 16, row-major
};

struct CollectedPlan {
  uint32_t workpieces = 0;  // from Accepted
  std::vector<cellplan::v1::WorkpieceSolution> ik;
  std::vector<cellplan::v1::SequenceChosen> sequences;  // one per (re-)sequencing round
  std::vector<cellplan::v1::SegmentPlanned> segments;   // execution order, as streamed
  cellplan::v1::PlanSummary summary;
  bool has_summary = false;
  double grasp_dwell_s = 0, putaway_dwell_s = 0;  // from the task, for the script

  // Adds one event. Throws StatusError(DATA_LOSS) when a segment arrives out of order.
  void Add(const cellplan::v1::PlanEvent& event);
};

// plan.json's name of a segment kind: transfer, grasp_approach, grasp_retreat, put_approach,
// put_retreat.
std::string KindName(cellplan::v1::SegmentKind kind);

nlohmann::json PlanToJson(const CollectedPlan& plan, const RobotInfo& robot);
std::string PlanJsonText(const CollectedPlan& plan, const RobotInfo& robot);  // pretty, 2 spaces

// The trajectory between two timed points at time t (clamped to [a.t, b.t]): cubic Hermite on q
// and qd, linear when velocities are missing. The one interpolation of plan output (URScript, viewer).
std::vector<double> InterpolateTrajectory(const cellplan::v1::TrajectoryPoint& a,
                                          const cellplan::v1::TrajectoryPoint& b, double t);

struct UrScriptOptions {
  double servo_dt = 0.008;       // s; the controller's servo period (CB3: 0.008, e-Series: 0.002)
  double lookahead_time = 0.1;   // s, servoj smoothing
  double gain = 300;
  double approach_speed = 0.5;   // rad/s, movej to the start configuration
  double approach_accel = 1.0;   // rad/s^2
  // Linear moves as movel (the controller times them; the plan's timing then differs) instead
  // of servoj at the planned times.
  bool movel = false;
  double movel_speed = 0.25;  // m/s
  double movel_accel = 1.2;   // m/s^2
};

// A URScript program: movej to the start, then every segment resampled (cubic Hermite on q, qd) at
// servo_dt and streamed with servoj (linear moves too, unless options.movel); the gripper hooks
// cellplan_gripper_close() / cellplan_gripper_open() at every grasp / put-down pose, before the
// move that leaves it, then the planned dwell.
std::string PlanToUrScript(const CollectedPlan& plan, const UrScriptOptions& options = {});

}  // namespace cellplan::client
