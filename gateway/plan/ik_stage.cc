#include "gateway/plan/ik_stage.h"

#include <algorithm>
#include <condition_variable>
#include <memory>
#include <mutex>

#include "common/concurrency/task_pool.h"
#include "gateway/plan/candidates.h"
#include "gateway/plan/tray_blockers.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

// One SolveWorkpieces call. Written by its pool job under the stage's mutex, read by the
// calling thread once `done`.
struct Batch {
  std::vector<int> wps;
  Status status;
  pb::SolveWorkpiecesResponse response;
  bool done = false;
};

pb::SolveWorkpiecesRequest BatchRequest(const PlanContext& ctx, const PlanInput& input,
                                        const std::vector<int>& wps,
                                        const std::vector<pb::PresentWorkpiece>& tray) {
  const pb::PlanRequest& req = ctx.request;
  pb::SolveWorkpiecesRequest call;
  ctx.scene.Fill(&call);
  // Every batch sees the whole tray: its grasps' blockers may be in other batches.
  for (const auto& p : tray) *call.add_tray() = p;
  for (int i : wps) {
    const auto& w = req.task().workpieces(i);
    auto* out = call.add_workpieces();
    out->set_id(w.id());
    out->set_type(input.types[i]);
    *out->mutable_grasp_poses() = w.grasp_poses();
    *out->mutable_putaway_poses() = w.putaway_poses();
    out->set_symmetry(w.symmetry());
    *out->mutable_linear() = input.linear[i];
  }
  return call;
}

}  // namespace

std::string GlobalField(const std::string& field, const std::vector<int>& batch) {
  const std::string prefix = "workpieces[";
  if (field.rfind(prefix, 0) != 0) return field;
  size_t close = field.find(']');
  if (close == std::string::npos) return field;
  size_t local = 0;
  try {
    local = std::stoul(field.substr(prefix.size(), close - prefix.size()));
  } catch (...) {
    return field;
  }
  if (local >= batch.size()) return field;
  return "task.workpieces[" + std::to_string(batch[local]) + "]" + field.substr(close + 1);
}

Status SolveIk(const PlanContext& ctx, const PlanInput& input,
               const std::function<void(const pb::WorkpieceSolution&)>& on_solved, IkResult* out) {
  const Clock::time_point t0 = Clock::now();
  const int n = ctx.request.task().workpieces_size();
  const int per = std::max(1, ctx.options.ik_batch);
  const CandidateLimits limits{ctx.options.max_candidates, ctx.options.same_turn_as_start};
  out->solutions.assign(n, pb::WorkpieceSolution());
  out->feasible.assign(n, false);
  std::vector<std::shared_ptr<Batch>> batches;
  for (int b = 0; b < n; b += per) {
    auto r = std::make_shared<Batch>();
    for (int i = b; i < std::min(n, b + per); ++i) r->wps.push_back(i);
    batches.push_back(r);
  }
  const std::vector<pb::PresentWorkpiece> tray =
      TrayPieces(ctx.request.task(), input.types, ctx.request.cell());
  std::mutex mu;
  std::condition_variable cv;
  {
    concurrency::TaskPool pool(ctx.options.max_parallel_calls);
    for (auto& r : batches) {
      pool.Submit([&, r] {
        const pb::SolveWorkpiecesRequest call = BatchRequest(ctx, input, r->wps, tray);
        pb::SolveWorkpiecesResponse response;
        Status s = ctx.backends.SolveWorkpieces(call, &response, ctx.deadline);
        std::lock_guard<std::mutex> lock(mu);
        r->status = s;
        r->response = std::move(response);
        r->done = true;
        cv.notify_all();
      });
    }
    // Handed on in completion order; the first error ends the plan (the pool drops the queued
    // batches and joins the running ones).
    std::vector<bool> handed(batches.size(), false);
    size_t remaining = batches.size();
    std::unique_lock<std::mutex> lock(mu);
    while (remaining > 0) {
      cv.wait(lock, [&] {
        for (size_t b = 0; b < batches.size(); ++b)
          if (batches[b]->done && !handed[b]) return true;
        return false;
      });
      for (size_t b = 0; b < batches.size(); ++b) {
        if (!batches[b]->done || handed[b]) continue;
        handed[b] = true;
        --remaining;
        Batch& r = *batches[b];
        if (!r.status.ok()) {
          Status s = r.status;
          s.field = GlobalField(s.field, r.wps);
          s.message = "ik: " + s.message;
          return s;
        }
        if (r.response.workpieces_size() != static_cast<int>(r.wps.size()))
          return {StatusCode::kInternal, "ik answered " +
                                             std::to_string(r.response.workpieces_size()) +
                                             " workpieces for a batch of " +
                                             std::to_string(r.wps.size()), ""};
        lock.unlock();  // done batches are no longer written
        for (size_t k = 0; k < r.wps.size(); ++k) {
          const int i = r.wps[k];
          pb::WorkpieceSolution& sol = out->solutions[i];
          sol = std::move(*r.response.mutable_workpieces(static_cast<int>(k)));
          out->feasible[i] = sol.feasible() && sol.grasp_size() > 0 && sol.putaway_size() > 0;
          // The sequencer, and the ik_done event, get the pruned candidates only.
          if (out->feasible[i]) {
            PruneCandidates(sol.mutable_grasp(), input.start, input.robot, limits);
            PruneCandidates(sol.mutable_putaway(), input.start, input.robot, limits);
          }
          on_solved(sol);
        }
        lock.lock();
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    if (out->feasible[i]) continue;
    std::string reason = out->solutions[i].reason();
    if (reason.empty())
      reason = out->solutions[i].grasp_size() == 0 ? "no valid grasp configuration"
                                                   : "no valid put-down configuration";
    out->unreachable.push_back({i, reason});
  }
  // Grasps blocked by neighbours that never leave; pieces no order can pick (issue #15).
  ResolveBlockers(ctx.request.task(), out);
  out->ms = MsBetween(t0, Clock::now());
  return Status::Ok();
}

}  // namespace cellplan::gateway::plan
