#include "gateway/plan/first_segment.h"

#include <atomic>
#include <exception>
#include <optional>
#include <thread>

#include "gateway/plan/linear_moves.h"

namespace cellplan::gateway::plan {

Status StreamFirstWhileChoosing(const PlanContext& ctx, const PickGraph& graph,
                                const PlanInput& input, SegmentDispatcher& dispatcher,
                                TrajectoryStream& stream, const EventSink& sink,
                                SequenceQuery base, SequenceChoice choice, Learnt* learnt,
                                std::vector<NodeId>* path, NodeId* at) {
  const NodeId pin = choice.path[1];
  base.first = pin;
  *path = choice.path;
  const SegmentTicket first = dispatcher.Dispatch({(*path)[0], pin});
  std::atomic<bool> stop{false};
  std::optional<ConnectedChoice> settled;  // written by the chooser, read after the join
  std::exception_ptr chooser_error;
  const std::optional<ImproveSettings> improve =
      PathAware(ctx) ? ImproveSettingsFor(ctx) : std::nullopt;
  MoveCosts costs = learnt->costs;  // the chooser's; handed back after the join
  ImproveResult improved;
  std::thread chooser([&, advisor = learnt->advisor, verdicts = learnt->verdicts.arcs(),
                       stats = learnt->stats, choice = std::move(choice)]() mutable {
    try {
      settled = ChooseConnectedAndImprove(
          ctx, graph, input, std::move(advisor), base, verdicts, std::move(choice),
          std::move(stats), [&](const Arc& a) { return dispatcher.Covered(a); }, &stop,
          improve ? &*improve : nullptr, &costs, &improved);
    } catch (...) {
      chooser_error = std::current_exception();
    }
  });
  // Joined on every way out, also when Emit throws (the stream's write failed).
  struct Join {
    std::thread& t;
    std::atomic<bool>& stop;
    ~Join() {
      stop = true;
      if (t.joinable()) t.join();
    }
  } join{chooser, stop};
  const bool in_time = dispatcher.WaitDone(first);
  const uint32_t count = SegmentCount(graph, *path, path->size() - 1);
  const bool streamed = in_time && first->status.ok();
  if (streamed) {
    stream.Emit((*path)[0], pin, *first, count);
    dispatcher.Streamed({(*path)[0], pin});
  }
  // A failed segment 0 makes the pinned order moot: no further rounds around it.
  if (!in_time || !first->status.ok()) stop = true;
  chooser.join();
  if (chooser_error) std::rethrow_exception(chooser_error);
  if (!in_time) return SegmentDeadlinePassed();
  ConnectedChoice& result = *settled;
  learnt->costs = std::move(costs);
  learnt->improve_rounds = std::move(improved.rounds);
  learnt->improve_stopped = std::move(improved.stopped);
  learnt->left_out = std::move(improved.left_out);
  const bool changed = result.changed;
  SequenceChoice chosen = std::move(result.choice);
  learnt->Adopt(std::move(result));
  if (chosen.path.size() < 2 || !(chosen.path[1] == pin))
    return {StatusCode::kInternal, "sequencing did not keep the committed first pick", ""};
  *path = std::move(chosen.path);
  if (changed) sink(chosen.event);
  if (streamed) {  // the move and its linear moves are out: the rest begins at the pin
    path->erase(path->begin());
    *at = pin;
  }
  return Status::Ok();
}

}  // namespace cellplan::gateway::plan
