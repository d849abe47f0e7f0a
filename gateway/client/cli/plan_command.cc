#include "gateway/client/cli/plan_command.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>

#include "cellplan/v1/gateway.pb.h"
#include "common/config/cell_file.h"
#include "common/kinematics/robot_proto.h"
#include "common/rpc/client.h"
#include "gateway/client/cli/exit_status.h"
#include "gateway/client/cli/plan_progress.h"
#include "gateway/client/cli/view_command.h"
#include "gateway/client/cli/write_file.h"
#include "gateway/client/plan_output.h"
#include "gateway/client/task_file.h"

namespace cellplan::client::cli {
namespace {

RobotInfo RobotInfoFrom(const v1::RobotModel& msg) {
  kinematics::RobotModel r = kinematics::RobotFromProto(msg, "robot");
  RobotInfo info;
  info.model = r.model;
  for (const auto& n : r.joint_names) info.joint_names.push_back(n);
  for (int j = 0; j < kinematics::kDof; ++j) {
    info.v_max.push_back(r.v_max[j]);
    info.a_max.push_back(r.a_max[j]);
  }
  info.tcp_offset_z = r.tcp_offset_z;
  const Eigen::Matrix4d m = r.base.matrix();
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) info.base_pose.push_back(m(i, k));
  return info;
}

void PrintSummary(const CollectedPlan& plan) {
  const auto& s = plan.summary;
  const auto& t = s.timing();
  std::printf("\n  %-28s %s\n", "status", s.status() == v1::PLAN_PARTIAL ? "PARTIAL" : "OK");
  std::printf("  %-28s %d planned, %d unreachable (of %u)\n", "workpieces", s.order_size(),
              s.unreachable_size(), plan.workpieces);
  std::printf("  %-28s %.3f s (straight-line sequence %.3f s)\n", "motion time", s.motion_time_s(),
              s.sequence_motion_time_s());
  std::printf("  %-28s %.3f s\n", "of which linear moves", s.linear_motion_s());
  std::printf("  %-28s %s%s, %u re-sequencing rounds\n", "sequencing solver", s.solver().c_str(),
              s.proven_optimal() ? " (proven optimal)" : "", s.resequence_rounds());
  std::printf("  %-28s %9.1f ms\n", "planning: inverse kinematics", t.ik_ms());
  std::printf("  %-28s %9.1f ms\n", "planning: sequencing", t.sequencing_ms());
  std::printf("  %-28s %9.1f ms\n", "planning: path planning", t.path_planning_ms());
  std::printf("  %-28s %9.1f ms\n", "time to first segment", t.first_segment_ms());
  std::printf("  %-28s %9.1f ms\n", "planning: total", t.total_ms());
  for (const auto& u : s.unreachable())
    std::printf("  unreachable %-16s %s\n", u.workpiece().c_str(), u.reason().c_str());
}

}  // namespace

int RunPlanCommand(const PlanArgs& a) {
  v1::PlanRequest request;
  RobotInfo robot;
  try {
    config::CellFile cell = config::LoadCellFile(a.cell);
    TaskContext ctx;
    ctx.robot = cell.robot;
    if (cell.cell.workpiece_types_size() > 0) ctx.default_type = cell.cell.workpiece_types(0).name();
    *request.mutable_task() = LoadTaskFile(a.task, ctx);
    robot = RobotInfoFrom(cell.robot);
    *request.mutable_robot() = std::move(cell.robot);
    request.mutable_options()->set_improve_budget_ms(a.improve_budget_ms);
    *request.mutable_cell() = std::move(cell.cell);
  } catch (const StatusError& e) {
    PrintError(e.status());
    return ExitCodeFor(e.status());
  }
  CollectedPlan plan;
  plan.grasp_dwell_s = request.task().grasp_dwell_s();
  plan.putaway_dwell_s = request.task().putaway_dwell_s();

  rpc::ClientOptions co;
  co.endpoints = {a.gateway};
  co.max_attempts = 1;
  a.curve.Apply(&co);
  std::unique_ptr<rpc::Client> client_ptr;
  try {
    client_ptr = std::make_unique<rpc::Client>(co);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cellplan: error: %s\n", e.what());
    return kExitBadInput;
  }
  rpc::Client& client = *client_ptr;
  rpc::CallOptions call;
  call.deadline = std::chrono::milliseconds(a.deadline_ms);
  Progress progress;
  Status stream_error;
  Status s = client.CallStream<v1::PlanEvent>(
      "cellplan.v1.Gateway/Plan", request,
      [&](const v1::PlanEvent& e) {
        progress.On(e);
        try {
          plan.Add(e);
        } catch (const StatusError& err) {
          if (stream_error.ok()) stream_error = err.status();
        }
      },
      call);
  progress.Done();
  if (s.ok() && !stream_error.ok()) s = stream_error;
  if (s.ok() && !plan.has_summary) s = {StatusCode::kDataLoss, "the plan stream ended without a summary", ""};
  if (!s.ok()) {
    PrintError(s);
    return ExitCodeFor(s);
  }
  if (!WriteFile(a.out, PlanJsonText(plan, robot))) return kExitOther;
  if (!a.urscript.empty() &&
      !WriteFile(a.urscript, PlanToUrScript(plan, {.movel = a.urscript_movel}))) {
    return kExitOther;
  }
  if (!a.view.empty()) {
    try {
      if (!WriteFile(a.view, ViewPageText(PlanToJson(plan, robot), request.robot(), request.cell(),
                                          &request.task()))) {
        return kExitOther;
      }
    } catch (const StatusError& e) {
      PrintError(e.status());
      return kExitOther;
    }
  }
  PrintSummary(plan);
  return plan.summary.status() == v1::PLAN_PARTIAL ? kExitPartial : kExitOk;
}

}  // namespace cellplan::client::cli
