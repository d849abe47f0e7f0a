#include "services/sequencing/lib/instance_json.h"

#include <nlohmann/json.hpp>

#include "common/limits/budget_check.h"
#include "common/status/status.h"

namespace cellplan::sequencing {
namespace {

using nlohmann::json;

double Number(const json& j, const std::string& field) {
  if (!j.is_number()) ThrowInvalidArgument(field, "expected a number, got " + std::string(j.type_name()));
  return j.get<double>();
}

Config Vector(const json& j, const std::string& field) {
  if (!j.is_array()) ThrowInvalidArgument(field, "expected an array of numbers");
  Config q;
  for (size_t k = 0; k < j.size(); ++k) q.push_back(Number(j[k], field + "[" + std::to_string(k) + "]"));
  return q;
}

std::vector<Config> Configs(const json& j, const std::string& field) {
  if (!j.is_array()) ThrowInvalidArgument(field, "expected an array of configurations");
  std::vector<Config> out;
  for (size_t k = 0; k < j.size(); ++k) out.push_back(Vector(j[k], field + "[" + std::to_string(k) + "]"));
  return out;
}

const json& Required(const json& obj, const char* key, const std::string& prefix = "") {
  auto it = obj.find(key);
  if (it == obj.end()) ThrowInvalidArgument(prefix + key, "missing");
  return *it;
}

// A per-joint limit: an array, or one number for every joint.
std::vector<double> Limits(const json& j, size_t dof, const std::string& field) {
  if (j.is_number()) return std::vector<double>(dof, j.get<double>());
  return Vector(j, field);
}

}  // namespace

SolverChoice ParseSolverChoice(const std::string& name, const std::string& field) {
  if (name == "auto") return SolverChoice::kAuto;
  if (name == "exact") return SolverChoice::kExact;
  if (name == "heuristic") return SolverChoice::kHeuristic;
  ThrowInvalidArgument(field, "must be auto, exact or heuristic, got \"" + name + "\"");
}

SequencingProblem ParseInstanceJson(const std::string& text, SolveOptions* options) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    ThrowInvalidArgument("json", std::string("not valid JSON: ") + e.what());
  }
  if (!doc.is_object()) ThrowInvalidArgument("json", "top level must be an object");
  SequencingProblem p;
  p.start = Vector(Required(doc, "start"), "start");
  p.end = Vector(Required(doc, "end"), "end");
  p.v_max = Limits(Required(doc, "v_max"), p.start.size(), "v_max");
  p.a_max = Limits(Required(doc, "a_max"), p.start.size(), "a_max");
  if (doc.contains("dwell_s")) p.grasp_dwell_s = p.putaway_dwell_s = Number(doc["dwell_s"], "dwell_s");
  if (doc.contains("grasp_dwell_s")) p.grasp_dwell_s = Number(doc["grasp_dwell_s"], "grasp_dwell_s");
  if (doc.contains("putaway_dwell_s")) p.putaway_dwell_s = Number(doc["putaway_dwell_s"], "putaway_dwell_s");
  const json& wps = Required(doc, "workpieces");
  if (!wps.is_array()) ThrowInvalidArgument("workpieces", "expected an array");
  for (size_t i = 0; i < wps.size(); ++i) {
    const std::string f = "workpieces[" + std::to_string(i) + "]";
    const json& w = wps[i];
    if (!w.is_object()) ThrowInvalidArgument(f, "expected an object");
    SeqWorkpiece wp;
    const json& id = Required(w, "id", f + ".");
    if (id.is_string()) wp.id = id.get<std::string>();
    else if (id.is_number_integer()) wp.id = std::to_string(id.get<long long>());
    else ThrowInvalidArgument(f + ".id", "expected a string");
    wp.grasp = Configs(Required(w, "grasp", f + "."), f + ".grasp");
    wp.putaway = Configs(Required(w, "putaway", f + "."), f + ".putaway");
    p.workpieces.push_back(std::move(wp));
  }
  if (doc.contains("precedence")) {
    const json& pr = doc["precedence"];
    if (!pr.is_array()) ThrowInvalidArgument("precedence", "expected an array of [before, after]");
    for (size_t i = 0; i < pr.size(); ++i) {
      const std::string f = "precedence[" + std::to_string(i) + "]";
      if (!pr[i].is_array() || pr[i].size() != 2) ThrowInvalidArgument(f, "expected [before, after]");
      std::string ab[2];
      for (int e = 0; e < 2; ++e) {
        const json& x = pr[i][e];
        if (x.is_string()) ab[e] = x.get<std::string>();
        else if (x.is_number_integer()) ab[e] = std::to_string(x.get<long long>());
        else ThrowInvalidArgument(f + "[" + std::to_string(e) + "]", "expected a workpiece id");
      }
      p.precedence.emplace_back(ab[0], ab[1]);
    }
  }
  if (options) {
    if (doc.contains("solver")) {
      if (!doc["solver"].is_string()) ThrowInvalidArgument("solver", "expected a string");
      options->solver = ParseSolverChoice(doc["solver"].get<std::string>(), "solver");
    }
    if (doc.contains("time_budget_ms")) {
      options->time_budget_ms = limits::BudgetMsOrDefault(Number(doc["time_budget_ms"], "time_budget_ms"),
                                                          options->time_budget_ms, "time_budget_ms");
    }
    if (doc.contains("seed")) {
      if (!doc["seed"].is_number_unsigned()) ThrowInvalidArgument("seed", "expected a non-negative integer");
      options->seed = doc["seed"].get<uint64_t>();
    }
  }
  ValidateSequencingProblem(p);
  return p;
}

nlohmann::json SolutionToJson(const SequencingSolution& s) {
  json j;
  j["order"] = s.order_ids;
  j["grasp_index"] = s.grasp_index;
  j["putaway_index"] = s.putaway_index;
  j["motion_time_s"] = s.motion_time_s;
  j["proven_optimal"] = s.proven_optimal;
  j["solve_ms"] = s.stats.solve_ms;
  j["solver"] = s.stats.solver;
  j["cost_matrix_ms"] = s.stats.cost_matrix_ms;
  j["iterations"] = s.stats.iterations;
  j["states"] = s.stats.states;
  return j;
}

nlohmann::json GtspSolutionToJson(const GtspFile& file, const GtspSolution& s) {
  json j;
  j["name"] = file.name;
  std::vector<int> tour;
  for (int v : s.tour) tour.push_back(v + 1);  // the file's 1-based ids
  j["tour"] = tour;
  j["cost"] = s.cost;
  j["proven_optimal"] = s.proven_optimal;
  j["solve_ms"] = s.stats.solve_ms;
  j["solver"] = s.stats.solver;
  j["iterations"] = s.stats.iterations;
  j["states"] = s.stats.states;
  return j;
}

}  // namespace cellplan::sequencing
