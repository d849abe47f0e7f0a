#pragma once
// The plan's motion for the page: its trajectory points as they are (the charts) and the robot
// sampled along them with the C++ forward kinematics (the 3D view), per segment.
#include <vector>

#include "common/kinematics/robot_model.h"
#include "gateway/client/view/plan_segments.h"
#include "gateway/client/view/view_data.h"

namespace cellplan::client::view {

// Samples `segs` at options.sample_rate_hz (lower when the plan would pass options.max_samples;
// segment ends exact) into out->segments and out->samples, and writes the "segments", "points",
// "samples" and "duration_s" of out->doc. Throws StatusError(INVALID_ARGUMENT, "segments") when
// even the segment ends pass max_samples.
void AddTrajectory(const std::vector<PlanSegment>& segs, const kinematics::RobotModel& robot,
                   const ViewOptions& options, ViewData* out);

}  // namespace cellplan::client::view
