#pragma once
// `cellplan view plan.json --cell CELL.yaml [--task TASK] [-o plan.html]`, and the page that
// `cellplan plan --view` writes too.
#include <nlohmann/json.hpp>
#include <string>

#include "cellplan/v1/gateway.pb.h"
#include "cellplan/v1/types.pb.h"

namespace cellplan::client::cli {

struct ViewArgs {
  std::string plan, cell, task, out;  // out empty: the plan's name with .html
};

// Writes the viewer page; returns the exit code.
int RunViewCommand(const ViewArgs& a);

// The viewer page of `plan_json` in the cell; throws StatusError on bad input.
std::string ViewPageText(const nlohmann::json& plan_json, const v1::RobotModel& robot,
                         const v1::CellModel& cell, const v1::Task* task);

}  // namespace cellplan::client::cli
