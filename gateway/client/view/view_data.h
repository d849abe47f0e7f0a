#pragma once
// What the viewer page embeds ("cellplan.view/1"): the cell, the robot's bodies as shapes in their
// link frames, and the robot's link poses at sampled times, all computed here with the C++
// kinematics (LinkFrames) and collision model (RobotBodies), so the page runs no kinematics of its
// own and shows exactly what the planner checked. Geometry-source agnostic: every body is a list of
// shapes (box, cylinder, sphere, capsule, mesh) posed in one of the frames the samples carry.
#include <Eigen/Geometry>
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cellplan/v1/gateway.pb.h"
#include "cellplan/v1/types.pb.h"
#include "common/kinematics/robot_model.h"
#include "gateway/client/view/float32_base64.h"  // how `doc` holds its large arrays

namespace cellplan::client::view {

// Frames the samples carry: LinkFrames order, [0] root link, [1..6] the links after joints 1..6,
// [7] flange, [8] TCP.
inline constexpr int kViewFrames = kinematics::kDof + 3;

struct ViewOptions {
  double sample_rate_hz = 30;  // link poses per second of motion (segment ends always sampled)
  int max_samples = 15000;     // whole plan; the rate drops for longer plans
  int max_mesh_triangles = 250000;  // all meshes together (robot and cell)
  std::string title;           // shown in the page header; default: the cell's name
};

struct ViewSegment {
  int index = 0;
  std::string from, to, holding, planner;
  std::string kind;  // plan.json's "kind" when present, else derived: approach, carry, put-back, retreat
  double t0 = 0, t1 = 0;  // s, first and last trajectory point
  double dwell_after_s = 0;  // until the next segment starts (the gripper acting)
  int first_sample = 0, sample_count = 0;
};

// The robot at the sampled times.
struct ViewSamples {
  std::vector<double> t;
  std::vector<kinematics::Joints> q;
  std::vector<std::array<Eigen::Isometry3d, kViewFrames>> frames;  // LinkFrames(robot, q)
};

struct ViewData {
  std::vector<ViewSegment> segments;
  ViewSamples samples;
  nlohmann::json doc;  // what the page embeds (large arrays as base64 little-endian float32)
};

// Builds the view of `plan` (plan.json, format "cellplan.plan/1", or a later one with the same
// fields) in the cell `robot` + `cell` (from the cell file). `task` (may be null) gives workpiece
// types and where unreachable workpieces lie. Throws StatusError(INVALID_ARGUMENT) naming the
// plan.json field at fault (e.g. "segments[3].points[2].q"), or a cell field.
ViewData BuildViewData(const nlohmann::json& plan, const cellplan::v1::RobotModel& robot,
                       const cellplan::v1::CellModel& cell, const cellplan::v1::Task* task,
                       const ViewOptions& options = {});

}  // namespace cellplan::client::view
