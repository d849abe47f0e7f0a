#pragma once
// `cellplan plan --cell CELL.yaml --task TASK --out plan.json [--urscript plan.script]
// [--gateway ENDPOINT] [--deadline-ms N] [--view plan.html]`: one plan streamed from the gateway.
#include <string>

#include "gateway/client/cli/curve_args.h"

namespace cellplan::client::cli {

struct PlanArgs {
  std::string cell, task, out, urscript, view, gateway = "tcp://127.0.0.1:5600";
  int deadline_ms = 60000;
  bool urscript_movel = false;
  double improve_budget_ms = 0;  // PlanOptions.improve_budget_ms (0 = the gateway's default)
  CurveArgs curve;
};

// Plans, writes the files asked for and prints the summary; returns the exit code (3 PARTIAL).
int RunPlanCommand(const PlanArgs& a);

}  // namespace cellplan::client::cli
