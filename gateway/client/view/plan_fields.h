#pragma once
// Reading plan.json's fields for the viewer: every problem throws
// StatusError(INVALID_ARGUMENT, FIELD) with "plan.json: FIELD: PROBLEM".
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace cellplan::client::view::plan_fields {

[[noreturn]] void Bad(const std::string& field, const std::string& problem);

// obj[key], which must exist; `field` names obj.
const nlohmann::json& Member(const nlohmann::json& obj, const char* key, const std::string& field);
std::string String(const nlohmann::json& obj, const char* key, const std::string& field);
double Number(const nlohmann::json& v, const std::string& field);  // finite
std::vector<double> Numbers(const nlohmann::json& v, size_t n, const std::string& field);
Eigen::Isometry3d Pose16(const nlohmann::json& v, const std::string& field);  // row-major, rigid

}  // namespace cellplan::client::view::plan_fields
