#include "gateway/client/view/plan_fields.h"

#include <cmath>

#include "cellplan/v1/types.pb.h"
#include "common/kinematics/robot_proto.h"
#include "common/status/status.h"

namespace cellplan::client::view::plan_fields {

using nlohmann::json;

void Bad(const std::string& field, const std::string& problem) {
  ThrowInvalidArgument(field, "plan.json: " + field + ": " + problem);
}

const json& Member(const json& obj, const char* key, const std::string& field) {
  if (!obj.is_object() || !obj.contains(key)) Bad(field + "." + key, "missing");
  return obj[key];
}

std::string String(const json& obj, const char* key, const std::string& field) {
  const json& v = Member(obj, key, field);
  if (!v.is_string()) Bad(field + "." + key, "must be a string");
  return v.get<std::string>();
}

double Number(const json& v, const std::string& field) {
  if (!v.is_number()) Bad(field, "must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) Bad(field, "must be finite");
  return x;
}

std::vector<double> Numbers(const json& v, size_t n, const std::string& field) {
  if (!v.is_array() || v.size() != n) Bad(field, "must be an array of " + std::to_string(n) + " numbers");
  std::vector<double> out;
  for (size_t i = 0; i < n; ++i) out.push_back(Number(v[i], field + "[" + std::to_string(i) + "]"));
  return out;
}

Eigen::Isometry3d Pose16(const json& v, const std::string& field) {
  const auto m = Numbers(v, 16, field);
  v1::Pose p;
  for (double x : m) p.add_m(x);
  return kinematics::PoseFromProto(p, field);
}

}  // namespace cellplan::client::view::plan_fields
