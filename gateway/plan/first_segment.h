#pragma once
// Stage 5a: the plan's start. Segment 0 is planned and streamed while the rest of the order is
// checked against the roadmaps and chosen again with its first pick kept.
#include <cstdint>
#include <vector>

#include "gateway/plan/connectivity_advisor.h"
#include "gateway/plan/improve_loop.h"
#include "gateway/plan/move_costs.h"
#include "gateway/plan/pick_graph.h"
#include "gateway/plan/plan_context.h"
#include "gateway/plan/plan_input.h"
#include "gateway/plan/recovery.h"
#include "gateway/plan/segment_dispatcher.h"
#include "gateway/plan/sequencer_stage.h"
#include "gateway/plan/trajectory_stream.h"

namespace cellplan::gateway::plan {

// What the pick loop learns as it goes. Thread model: the plan's calling thread only; the
// first-segment chooser works on copies and hands its results back (ConnectedChoice).
struct Learnt {
  ConnectivityAdvisor advisor;
  Verdicts verdicts;
  SequencerStats stats;
  uint32_t connectivity_rounds = 0;
  uint32_t resequence_rounds = 0;
  // Path-aware sequencing (improve_loop.h): the moves' estimates, the improvement rounds run, and
  // the candidates the improved order was chosen without.
  MoveCosts costs;
  std::vector<cellplan::v1::ImproveRound> improve_rounds;
  std::string improve_stopped;
  NodeSet left_out;

  void Adopt(ConnectedChoice&& c) {
    advisor = std::move(c.advisor);
    stats = std::move(c.stats);
    connectivity_rounds += c.rounds;
  }
};

// Plan start: segment 0 (path[0] -> path[1]) goes to the path service alone, so it does not
// share the path service's cores with the rest (time to first segment), and is streamed as soon
// as it is planned; meanwhile a second thread checks the order against the roadmaps, with path[1]
// pinned as the first pick, and (path-aware) runs the improvement rounds, on copies of what it
// needs. On return `path` begins at `*at`: the
// pinned grasp if segment 0 was streamed, else the start.
Status StreamFirstWhileChoosing(const PlanContext& ctx, const PickGraph& graph,
                                const PlanInput& input, SegmentDispatcher& dispatcher,
                                TrajectoryStream& stream, const EventSink& sink,
                                SequenceQuery base, SequenceChoice choice, Learnt* learnt,
                                std::vector<NodeId>* path, NodeId* at);

}  // namespace cellplan::gateway::plan
