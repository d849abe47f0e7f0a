#include "services/path/lib/linear_move.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "common/kinematics/cartesian_line.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/motion/motion_time.h"
#include "common/status/status.h"

namespace cellplan::path {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

void CheckEnd(const PlanningSpace& space, const Joints& q, const std::string& field) {
  for (int j = 0; j < kDof; ++j) {
    const std::string f = field + ".q[" + std::to_string(j) + "]";
    if (!std::isfinite(q[j])) ThrowInvalidArgument(f, "is not finite");
    if (q[j] < space.lower[j] || q[j] > space.upper[j])
      ThrowInvalidArgument(f, "is outside the joint limits");
  }
}

// q at parameter u in [0, 1] on the traced polyline (u_i = i / n) and its slope dq/du there.
void AtParameter(const std::vector<Joints>& q, double u, Joints* pos, Joints* slope) {
  const int n = static_cast<int>(q.size()) - 1;
  const double x = std::clamp(u, 0.0, 1.0) * n;
  const int i = std::min(n - 1, static_cast<int>(std::floor(x)));
  const double f = x - i;
  *pos = q[i] + f * (q[i + 1] - q[i]);
  *slope = (q[i + 1] - q[i]) * n;
}

}  // namespace

SegmentResult PlanLinearSegment(const kinematics::RobotModel& robot, const PlanningSpace& space,
                                const LinearRequest& request) {
  const Clock::time_point t0 = Clock::now();
  CheckEnd(space, request.start, request.field + ".start");
  CheckEnd(space, request.goal, request.field + ".goal");
  SegmentResult out;
  out.planner = "linear";
  for (const auto& [q, which] : {std::pair{request.start, "start"}, std::pair{request.goal, "goal"}}) {
    const StateCheck c = space.check(q);
    if (!c.valid) {
      out.outcome = SegmentOutcome::kStartOrGoalInvalid;
      out.field = request.field + "." + which;
      out.detail = std::string(which) + " configuration is in collision: " + c.body_a + " touches " +
                   c.body_b;
      return out;
    }
  }
  const Eigen::Isometry3d target = kinematics::ForwardKinematics(robot, request.goal);
  const kinematics::LineTrace trace = kinematics::TraceLine(robot, request.start, target);
  if (!trace.ok) {
    out.outcome = SegmentOutcome::kDisconnected;
    out.detail = "linear move: " + trace.reason;
    out.tried = "linear:infeasible";
    return out;
  }
  const double miss = (trace.q.back() - request.goal).cwiseAbs().maxCoeff();
  if (miss > 1e-4) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "is not where the straight TCP line from start ends on start's IK branch "
                  "(a joint differs by %.4f rad)",
                  miss);
    ThrowInvalidArgument(request.field + ".goal", buf);
  }
  std::string hit;
  const bool free = kinematics::VisitDense(trace, 0.5 * M_PI / 180, [&](const Joints& q) {
    const StateCheck c = space.check(q);
    if (!c.valid) hit = c.body_a + " touches " + c.body_b;
    return c.valid;
  });
  out.validate_ms = MsSince(t0);
  if (!free) {
    out.outcome = SegmentOutcome::kDisconnected;
    out.detail = "linear move: collision: " + hit;
    out.tried = "linear:collision";
    return out;
  }
  // The traced configurations are the path; the last is goal exactly.
  out.raw_path = trace.q;
  out.raw_path.back() = request.goal;
  out.waypoints = out.raw_path;
  out.max_line_deviation = trace.max_deviation;
  for (size_t i = 1; i < out.waypoints.size(); ++i)
    out.path_length_rad += (out.waypoints[i] - out.waypoints[i - 1]).norm();

  // Timing along u in [0, 1]: a rest-to-rest trapezoid whose speed keeps the TCP under
  // request.speed and every joint under v_max, and whose acceleration keeps every joint under
  // a_max including the curvature term |q''| udot^2 (q'' from the traced polyline's turns).
  const std::vector<Joints>& q = out.waypoints;
  const int n = static_cast<int>(q.size()) - 1;
  const double length = trace.s.back();
  Joints slope = Joints::Zero(), curve = Joints::Zero();
  for (int i = 0; i < n; ++i) slope = slope.cwiseMax(((q[i + 1] - q[i]) * n).cwiseAbs());
  for (int i = 1; i < n; ++i)
    curve = curve.cwiseMax(((q[i + 1] - 2 * q[i] + q[i - 1]) * n * n).cwiseAbs());
  constexpr double kMargin = 0.98;
  double ud = length > 0 ? request.speed / length : 1e9;
  for (int j = 0; j < kDof; ++j) {
    if (slope[j] > 0) ud = std::min(ud, space.v_max[j] / slope[j]);
    if (curve[j] > 0) ud = std::min(ud, std::sqrt(0.5 * space.a_max[j] / curve[j]));
  }
  ud *= kMargin;
  double udd = 1e9;
  for (int j = 0; j < kDof; ++j)
    if (slope[j] > 0) udd = std::min(udd, (space.a_max[j] - curve[j] * ud * ud) / slope[j]);
  udd *= kMargin;
  if (n == 0 || !(ud > 0) || !(udd > 0) || !std::isfinite(ud) || !std::isfinite(udd)) {
    ud = 1, udd = 4;  // start == goal: a zero move of 1 s, never a division by zero
  }
  const double duration = motion::JointMoveTime(1.0, ud, udd);
  const motion::TrapezoidProfile profile = motion::MakeSynchronisedProfile(1.0, duration, ud, udd);
  const int samples = std::max(1, static_cast<int>(std::ceil(duration / request.sample_period)));
  for (int k = 0; k <= samples; ++k) {
    const double t = k == samples ? duration : k * request.sample_period;
    if (t > duration) break;
    double u = 0, v = 0, a = 0;
    profile.Sample(t, &u, &v, &a);
    TimedPoint p;
    p.t = t;
    Joints dq;
    AtParameter(q, u, &p.q, &dq);
    if (k == samples) p.q = request.goal;
    p.qd = dq * v;
    p.qdd = dq * a;
    out.trajectory.points.push_back(p);
    out.tcp_path.push_back(kinematics::ForwardKinematics(robot, p.q));
  }
  out.trajectory.duration = duration;
  out.straight_duration_s = duration;
  out.plan_ms = MsSince(t0);
  out.tried = "linear:planned";
  return out;
}

}  // namespace cellplan::path
