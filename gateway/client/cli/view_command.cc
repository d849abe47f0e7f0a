#include "gateway/client/cli/view_command.h"

#include <cstdio>
#include <fstream>

#include "common/config/cell_file.h"
#include "common/status/status.h"
#include "gateway/client/cli/exit_status.h"
#include "gateway/client/cli/write_file.h"
#include "gateway/client/task_file.h"
#include "gateway/client/view/view_data.h"
#include "gateway/client/view/view_page.h"

namespace cellplan::client::cli {

std::string ViewPageText(const nlohmann::json& plan_json, const v1::RobotModel& robot,
                         const v1::CellModel& cell, const v1::Task* task) {
  return view::RenderViewPage(view::BuildViewData(plan_json, robot, cell, task).doc);
}

int RunViewCommand(const ViewArgs& a) {
  std::string out = a.out;
  if (out.empty()) {
    const size_t dot = a.plan.rfind('.');
    const size_t slash = a.plan.rfind('/');
    out = (dot != std::string::npos && (slash == std::string::npos || dot > slash) ? a.plan.substr(0, dot) : a.plan) +
          ".html";
  }
  try {
    config::CellFile cell = config::LoadCellFile(a.cell);
    std::ifstream in(a.plan, std::ios::binary);
    if (!in) throw StatusError({StatusCode::kInvalidArgument, "cannot read " + a.plan, "plan"});
    nlohmann::json plan_json;
    try {
      plan_json = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw StatusError({StatusCode::kInvalidArgument, a.plan + ": not JSON: " + e.what(), "plan"});
    }
    v1::Task task;
    if (!a.task.empty()) {
      TaskContext ctx;
      ctx.robot = cell.robot;
      if (cell.cell.workpiece_types_size() > 0) ctx.default_type = cell.cell.workpiece_types(0).name();
      task = LoadTaskFile(a.task, ctx);
    }
    const std::string page = ViewPageText(plan_json, cell.robot, cell.cell, a.task.empty() ? nullptr : &task);
    if (!WriteFile(out, page)) return kExitOther;
    std::fprintf(stderr, "cellplan: wrote %s (%.1f MB)\n", out.c_str(), page.size() / 1e6);
    return kExitOk;
  } catch (const StatusError& e) {
    PrintError(e.status());
    return ExitCodeFor(e.status());
  }
}

}  // namespace cellplan::client::cli
