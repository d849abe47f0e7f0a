#include "gateway/client/view/plan_segments.h"

#include <cmath>

#include "gateway/client/view/plan_fields.h"

namespace cellplan::client::view {
namespace {

using nlohmann::json;
using namespace plan_fields;

std::string DeriveKind(const PlanSegment& s) {
  if (!s.holding.empty()) return s.from == s.to ? "put-back" : "carry";
  if (s.to == "end") return "retreat";
  if (s.to.rfind("grasp:", 0) == 0) return "approach";
  return "move";
}

}  // namespace

std::vector<PlanSegment> ReadSegments(const json& plan, int dof) {
  const json& segs = Member(plan, "segments", "plan");
  if (!segs.is_array()) Bad("segments", "must be an array");
  std::vector<PlanSegment> out;
  double last_t = -INFINITY;
  for (size_t k = 0; k < segs.size(); ++k) {
    const std::string f = "segments[" + std::to_string(k) + "]";
    const json& s = segs[k];
    PlanSegment p;
    p.from = String(s, "from", f);
    p.to = String(s, "to", f);
    p.planner = s.contains("planner") && s["planner"].is_string() ? s["planner"].get<std::string>() : "";
    if (s.contains("holding") && !s["holding"].is_null()) p.holding = String(s, "holding", f);
    if (s.contains("kind") && s["kind"].is_string()) p.kind = s["kind"].get<std::string>();
    if (p.kind.empty()) p.kind = DeriveKind(p);
    const json& pts = Member(s, "points", f);
    if (!pts.is_array() || pts.empty()) Bad(f + ".points", "must be a non-empty array");
    for (size_t i = 0; i < pts.size(); ++i) {
      const std::string pf = f + ".points[" + std::to_string(i) + "]";
      v1::TrajectoryPoint tp;
      tp.set_t(Number(Member(pts[i], "t", pf), pf + ".t"));
      if (tp.t() < last_t) Bad(pf + ".t", "times must not decrease");
      last_t = tp.t();
      for (double x : Numbers(Member(pts[i], "q", pf), dof, pf + ".q")) tp.add_q(x);
      if (pts[i].contains("qd") && pts[i]["qd"].is_array() && !pts[i]["qd"].empty()) {
        for (double x : Numbers(pts[i]["qd"], dof, pf + ".qd")) tp.add_qd(x);
      }
      p.points.push_back(std::move(tp));
    }
    out.push_back(std::move(p));
  }
  return out;
}

kinematics::Joints PointJoints(const v1::TrajectoryPoint& p) {
  kinematics::Joints j;
  for (int i = 0; i < kinematics::kDof; ++i) j[i] = p.q(i);
  return j;
}

}  // namespace cellplan::client::view
