#include "gateway/plan/segment_dispatcher.h"

#include <algorithm>
#include <tuple>

#include "gateway/plan/linear_moves.h"
#include "gateway/segment_call.h"

namespace cellplan::gateway::plan {

namespace pb = cellplan::v1;

SegmentDispatcher::SegmentDispatcher(const PlanContext& ctx, const PickGraph& graph)
    : ctx_(ctx), graph_(graph), streamed_(graph, ctx.request.cell()),
      pool_(ctx.options.max_parallel_calls) {}

SegmentDispatcher::~SegmentDispatcher() = default;

WorldState SegmentDispatcher::StreamedWorld() const {
  std::lock_guard<std::mutex> lock(mu_);
  return streamed_;
}

void SegmentDispatcher::Streamed(const Arc& move) {
  std::lock_guard<std::mutex> lock(mu_);
  before_streamed_ = streamed_.Key();
  streamed_.Apply(move);
}

void SegmentDispatcher::StreamedPutBack() {
  std::lock_guard<std::mutex> lock(mu_);
  streamed_.PutBack();
}

SegmentTicket SegmentDispatcher::Dispatch(const Arc& move) { return Dispatch(move, StreamedWorld()); }

SegmentTicket SegmentDispatcher::Dispatch(const Arc& move, const WorldState& world) {
  std::lock_guard<std::mutex> lock(mu_);
  auto& slots = cache_[move];
  for (const auto& r : slots) {
    if (r->world == world.Key()) return r;
  }
  std::shared_ptr<SegmentResult> result = std::make_shared<SegmentResult>();
  result->move = move;
  result->world = world.Key();
  slots.push_back(result);
  pb::PlanSegmentRequest call;
  ctx_.scene.Fill(&call);
  auto* spec = call.mutable_segment();
  spec->set_index(dispatched_++);
  // The move's linear moves get their indices now, in dispatch order, so that the transfers'
  // indices (their planners' seeds) do not depend on which pool job runs first.
  const uint32_t linear_index = dispatched_;
  dispatched_ += static_cast<uint32_t>(LinearKinds(graph_, move.to).size());
  *spec->mutable_start() = graph_.Exit(move.from);
  *spec->mutable_goal() = graph_.Entry(move.to);
  if (move.to.kind == pb::SeqNode::PUTAWAY) spec->set_holding(graph_.Type(move.to.workpiece));
  if (ctx_.options.workpiece_obstacles)
    for (auto& w : world.PresentDuring(move, pb::SEGMENT_KIND_TRANSFER)) *spec->add_present() = std::move(w);
  const auto& o = ctx_.request.options();
  call.mutable_options()->set_time_budget_ms(
      o.segment_budget_ms() > 0 ? o.segment_budget_ms() : ctx_.options.default_segment_budget_ms);
  call.mutable_options()->set_seed(o.seed());
  pool_.Submit([this, result, linear_index, world, call = std::move(call)] {
    SegmentAnswer a = PlanSegmentWithRetry(ctx_.backends, call, ctx_.deadline,
                                           ctx_.options.segment_retry_budget_factor);
    Status linear_status;
    bool linear_no_path = false;
    std::vector<LinearPiece> pieces;
    if (a.planned()) {
      SegmentResult scratch;
      PlanLinear(result->move, world, linear_index, &scratch, &linear_status, &linear_no_path);
      pieces = std::move(scratch.linear);
    }
    std::lock_guard<std::mutex> lock(mu_);
    if (a.planned() && !linear_status.ok()) {
      result->no_path = linear_no_path;
      result->status = linear_status;
    } else if (a.planned()) {
      result->segment = std::move(a.segment);
      result->linear = std::move(pieces);
    } else if (a.no_path()) {
      result->no_path = true;
      result->status = {StatusCode::kNotFound, a.detail, ""};
    } else {
      result->status = a.status;
    }
    result->done = true;
    cv_.notify_all();
  });
  return result;
}

void SegmentDispatcher::PlanLinear(const Arc& move, const WorldState& world, uint32_t first_index,
                                   SegmentResult* result, Status* status, bool* no_path) {
  const NodeId& to = move.to;
  const double speed = LinearSpeed(ctx_.request.task());
  uint32_t index = first_index;
  for (const pb::SegmentKind kind : LinearKinds(graph_, to)) {
    const LinearKey key{to.kind, to.workpiece, to.candidate, kind, world.Key()};
    pb::PlanSegmentRequest call;
    {
      std::lock_guard<std::mutex> lock(mu_);
      const auto it = linear_.find(key);
      if (it != linear_.end()) {
        result->linear.push_back({kind, *it->second});
        continue;
      }
    }
    ctx_.scene.Fill(&call);
    call.mutable_segment()->set_index(index++);
    FillLinearSpec(graph_, to, kind, speed, call.mutable_segment());
    if (ctx_.options.workpiece_obstacles)
      for (auto& w : world.PresentDuring(move, kind)) *call.mutable_segment()->add_present() = std::move(w);
    call.mutable_options()->set_seed(ctx_.request.options().seed());
    // A line has no search: its answer does not depend on the budget, so no retry.
    SegmentAnswer a = PlanSegmentWithRetry(ctx_.backends, call, ctx_.deadline, 0);
    const std::string what = pb::SegmentKind_Name(kind) + " of " + graph_.Label(to);
    if (!a.planned()) {
      *no_path = a.no_path();
      *status = a.no_path() ? Status{StatusCode::kNotFound, what + ": " + a.detail, ""} : a.status;
      if (!a.no_path()) status->message = what + ": " + status->message;
      return;
    }
    auto planned = std::make_shared<const pb::Segment>(std::move(a.segment));
    {
      std::lock_guard<std::mutex> lock(mu_);
      linear_.emplace(key, planned);
    }
    result->linear.push_back({kind, *planned});
  }
}

const pb::Segment* SegmentDispatcher::StreamedLinear(const NodeId& n, pb::SegmentKind kind) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = linear_.find(LinearKey{n.kind, n.workpiece, n.candidate, kind, before_streamed_});
  return it == linear_.end() ? nullptr : it->second.get();
}

bool SegmentDispatcher::WaitDone(const SegmentTicket& t) {
  std::unique_lock<std::mutex> lock(mu_);
  return cv_.wait_until(lock, ctx_.deadline, [&] { return t->done; });
}

bool SegmentDispatcher::WaitAnyPathOrAll(const std::vector<SegmentTicket>& tickets) {
  std::unique_lock<std::mutex> lock(mu_);
  return cv_.wait_until(lock, ctx_.deadline, [&] {
    bool all = true;
    for (const auto& r : tickets) {
      if (r->done && r->status.ok()) return true;
      all &= r->done;
    }
    return all;
  });
}

bool SegmentDispatcher::Done(const SegmentTicket& t) const {
  std::lock_guard<std::mutex> lock(mu_);
  return t->done;
}

bool SegmentDispatcher::DoneOk(const SegmentTicket& t) const {
  std::lock_guard<std::mutex> lock(mu_);
  return t->done && t->status.ok();
}

bool SegmentDispatcher::DoneFailed(const SegmentTicket& t) const {
  std::lock_guard<std::mutex> lock(mu_);
  return t->done && !t->status.ok();
}

bool SegmentDispatcher::Covered(const Arc& move) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = cache_.find(move);
  if (it == cache_.end()) return false;
  for (const auto& r : it->second) {
    if (!(r->done && !r->status.ok())) return true;
  }
  return false;
}

std::vector<Arc> SegmentDispatcher::KnownFailures() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<Arc> out;
  for (const auto& [move, results] : cache_) {
    for (const auto& r : results) {
      if (!r->done || r->status.ok() || IsFatal(*r, ctx_.deadline)) continue;
      out.push_back(move);
      break;
    }
  }
  // In a fixed order, so that the sequencer's requests do not depend on the hash.
  const auto key = [](const Arc& a) {
    return std::make_tuple(a.from.kind, a.from.workpiece, a.from.candidate, a.to.kind,
                           a.to.workpiece, a.to.candidate);
  };
  std::sort(out.begin(), out.end(), [&](const Arc& a, const Arc& b) { return key(a) < key(b); });
  return out;
}

std::vector<std::pair<Arc, double>> SegmentDispatcher::KnownDurations() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::pair<Arc, double>> out;
  for (const auto& [move, results] : cache_) {
    // The first world's duration stands for the move's (deterministic: the first asked).
    const auto& r = results.front();
    if (r->done && r->status.ok()) out.emplace_back(move, r->segment.duration_s());
  }
  const auto key = [](const std::pair<Arc, double>& p) {
    const Arc& a = p.first;
    return std::make_tuple(a.from.kind, a.from.workpiece, a.from.candidate, a.to.kind,
                           a.to.workpiece, a.to.candidate);
  };
  std::sort(out.begin(), out.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
  return out;
}

}  // namespace cellplan::gateway::plan
