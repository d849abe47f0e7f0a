#include "gateway/client/view/trajectory_json.h"

#include <algorithm>
#include <cmath>

#include "common/kinematics/forward_kinematics.h"
#include "gateway/client/plan_output.h"
#include "gateway/client/view/float32_base64.h"
#include "gateway/client/view/plan_fields.h"

namespace cellplan::client::view {
namespace {

using nlohmann::json;

kinematics::Joints ToJoints(const std::vector<double>& q) {
  kinematics::Joints j;
  for (int i = 0; i < kinematics::kDof; ++i) j[i] = q[i];
  return j;
}

// Sample times of one segment: its first point, every 1/rate, its last point.
std::vector<double> SampleTimes(double t0, double t1, double dt) {
  std::vector<double> ts{t0};
  const int n = static_cast<int>(std::floor((t1 - t0) / dt));
  for (int i = 1; i <= n; ++i) {
    const double t = t0 + i * dt;
    if (t1 - t > 0.25 * dt) ts.push_back(t);
  }
  if (t1 > t0) ts.push_back(t1);
  return ts;
}

kinematics::Joints JointsAt(const std::vector<v1::TrajectoryPoint>& pts, double t, size_t* cursor) {
  while (*cursor + 2 < pts.size() && pts[*cursor + 1].t() <= t) ++*cursor;
  const size_t b = std::min(*cursor + 1, pts.size() - 1);
  return ToJoints(InterpolateTrajectory(pts[*cursor], pts[b], t));
}

void AppendPose(const Eigen::Isometry3d& p, std::vector<float>* out) {
  const Eigen::Quaterniond q(p.linear());
  const Eigen::Vector3d t = p.translation();
  for (double x : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) out->push_back(static_cast<float>(x));
}

}  // namespace

void AddTrajectory(const std::vector<PlanSegment>& segs, const kinematics::RobotModel& robot,
                   const ViewOptions& options, ViewData* out) {
  constexpr int kDof = kinematics::kDof;
  json& doc = out->doc;
  double motion = 0;
  for (const auto& s : segs) motion += s.points.back().t() - s.points.front().t();
  double dt = 1.0 / std::max(options.sample_rate_hz, 1e-3);
  // Each segment adds up to two samples beyond the rate (its ends).
  const double budget = std::max(1.0, double(options.max_samples) - 2.0 * double(segs.size()));
  if (motion / dt > budget) dt = motion / budget;
  if (double(segs.size()) * 2 > options.max_samples) {
    plan_fields::Bad("segments", "the plan has " + std::to_string(segs.size()) +
                                     " segments; the viewer samples at most " +
                                     std::to_string(options.max_samples / 2));
  }

  std::vector<float> pt_t, pt_q, pt_qd, s_t, s_q, s_pose;
  json jsegs = json::array();
  for (size_t k = 0; k < segs.size(); ++k) {
    const PlanSegment& s = segs[k];
    ViewSegment vs;
    vs.index = static_cast<int>(k);
    vs.from = s.from;
    vs.to = s.to;
    vs.holding = s.holding;
    vs.planner = s.planner;
    vs.kind = s.kind;
    vs.t0 = s.points.front().t();
    vs.t1 = s.points.back().t();
    vs.dwell_after_s = k + 1 < segs.size() ? std::max(0.0, segs[k + 1].points.front().t() - vs.t1) : 0.0;
    const int first_point = static_cast<int>(pt_t.size());
    for (const auto& p : s.points) {
      pt_t.push_back(static_cast<float>(p.t()));
      for (int j = 0; j < kDof; ++j) {
        pt_q.push_back(static_cast<float>(p.q(j)));
        pt_qd.push_back(p.qd_size() == kDof ? static_cast<float>(p.qd(j)) : 0.0f);
      }
    }
    vs.first_sample = static_cast<int>(out->samples.t.size());
    size_t cursor = 0;
    for (double t : SampleTimes(vs.t0, vs.t1, dt)) {
      // Ends are the plan's points themselves, not an interpolation.
      const kinematics::Joints q = t == vs.t0   ? PointJoints(s.points.front())
                                   : t == vs.t1 ? PointJoints(s.points.back())
                                                : JointsAt(s.points, t, &cursor);
      const auto frames = kinematics::LinkFrames(robot, q);
      out->samples.t.push_back(t);
      out->samples.q.push_back(q);
      out->samples.frames.push_back(frames);
      s_t.push_back(static_cast<float>(t));
      for (int j = 0; j < kDof; ++j) s_q.push_back(static_cast<float>(q[j]));
      for (const auto& f : frames) AppendPose(f, &s_pose);
    }
    vs.sample_count = static_cast<int>(out->samples.t.size()) - vs.first_sample;
    jsegs.push_back({{"index", vs.index},
                     {"from", vs.from},
                     {"to", vs.to},
                     {"kind", vs.kind},
                     {"holding", vs.holding.empty() ? json(nullptr) : json(vs.holding)},
                     {"planner", vs.planner},
                     {"t0", vs.t0},
                     {"t1", vs.t1},
                     {"dwell_after_s", vs.dwell_after_s},
                     {"first_point", first_point},
                     {"point_count", s.points.size()},
                     {"first_sample", vs.first_sample},
                     {"sample_count", vs.sample_count}});
    out->segments.push_back(std::move(vs));
  }
  doc["segments"] = std::move(jsegs);
  doc["points"] = {{"count", pt_t.size()},
                   {"t", Float32Base64(pt_t)},
                   {"q", Float32Base64(pt_q)},
                   {"qd", Float32Base64(pt_qd)}};
  doc["samples"] = {{"count", s_t.size()},
                    {"rate_hz", 1.0 / dt},
                    {"t", Float32Base64(s_t)},
                    {"q", Float32Base64(s_q)},
                    {"poses", Float32Base64(s_pose)}};  // per sample, per frame: x y z qx qy qz qw
  doc["duration_s"] = segs.empty() ? 0.0 : segs.back().points.back().t();
}

}  // namespace cellplan::client::view
