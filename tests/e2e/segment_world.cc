#include "tests/e2e/segment_world.h"

#include <cctype>
#include <vector>

namespace cellplan::e2e {

kinematics::Joints PointQ(const nlohmann::json& point) {
  const std::vector<double> v = point.at("q").get<std::vector<double>>();
  kinematics::Joints q;
  for (int k = 0; k < kinematics::kDof; ++k) q[k] = v.at(k);
  return q;
}

bool ReadSegmentCheckAs(const nlohmann::json& seg, SegmentCheckAs* out, std::string* problem) {
  const std::string name = seg.value("kind", std::string("transfer"));
  std::string upper = "SEGMENT_KIND_" + name;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (!v1::SegmentKind_Parse(upper, &out->kind)) {
    *problem = "unknown kind '" + name + "'";
    return false;
  }
  const auto& pts = seg.at("points");
  if (pts.size() < 2) {
    *problem = "fewer than 2 points";
    return false;
  }
  const std::string to = seg.at("to");
  const bool at_grasp = to.rfind("grasp:", 0) == 0;
  out->put_back = seg.value("planner", "") == "put-back" ||
                  (out->kind == v1::SEGMENT_KIND_PUT_APPROACH && at_grasp);
  out->a = PointQ(pts.front());
  out->b = PointQ(pts.back());
  out->check_kind = out->kind;
  if (out->put_back && out->kind == v1::SEGMENT_KIND_PUT_APPROACH) {
    out->check_kind = v1::SEGMENT_KIND_GRASP_RETREAT;
    std::swap(out->a, out->b);
  }
  return true;
}

}  // namespace cellplan::e2e
