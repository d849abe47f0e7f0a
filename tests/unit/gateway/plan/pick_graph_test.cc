#include "gateway/plan/pick_graph.h"

#include <gtest/gtest.h>

#include <unordered_set>

#include "stage_fixture.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

TEST(PickGraph, NodeIdsAreValuesStartAndEndIgnoreTheCandidate) {
  EXPECT_EQ(NodeId::Grasp(1, 2), NodeId::Grasp(1, 2));
  EXPECT_FALSE(NodeId::Grasp(1, 2) == NodeId::Grasp(1, 3));
  EXPECT_FALSE(NodeId::Grasp(1, 2) == NodeId::Putaway(1, 2));
  EXPECT_FALSE(NodeId::Grasp(1, 2) == NodeId::Grasp(0, 2));
  EXPECT_EQ(NodeId::Start(), (NodeId{pb::SeqNode::START, -1, 7}));
  EXPECT_EQ(NodeIdHash()(NodeId::Start()), NodeIdHash()(NodeId{pb::SeqNode::START, -1, 7}));
  EXPECT_FALSE(NodeId::Start() == NodeId::End());
}

TEST(PickGraph, NodesAndArcsKeySetsWithoutStrings) {
  std::unordered_set<NodeId, NodeIdHash> nodes;
  for (int wp = 0; wp < 20; ++wp)
    for (uint32_t c = 0; c < 20; ++c) {
      nodes.insert(NodeId::Grasp(wp, c));
      nodes.insert(NodeId::Putaway(wp, c));
    }
  EXPECT_EQ(nodes.size(), 800u);
  std::unordered_set<Arc, ArcHash> arcs{{NodeId::Start(), NodeId::Grasp(0, 1)},
                                        {NodeId::Grasp(0, 1), NodeId::Start()},
                                        {NodeId::Start(), NodeId::Grasp(0, 1)}};
  EXPECT_EQ(arcs.size(), 2u);  // direction matters, duplicates do not
}

TEST(PickGraph, LabelsConfigsAndWhatIsCarried) {
  StagePlan p({"a", "b"});
  p.Solve();
  const PickGraph& g = *p.graph;
  EXPECT_EQ(g.workpieces(), 2);
  EXPECT_EQ(g.Label(NodeId::Start()), "start");
  EXPECT_EQ(g.Label(NodeId::End()), "end");
  EXPECT_EQ(g.Label(NodeId::Grasp(1, 0)), "grasp:b");
  EXPECT_EQ(g.Label(NodeId::Putaway(0, 1)), "putaway:a");
  EXPECT_DOUBLE_EQ(g.Config(NodeId::End()).q(0), 0.05);
  EXPECT_EQ(g.Candidates(pb::SeqNode::GRASP, 0), 2u);
  // The fake's candidate c of workpiece i: q = (x_i, -0.5, 0.1 c) for a grasp.
  EXPECT_DOUBLE_EQ(g.Config(NodeId::Grasp(1, 1)).q(0), 0.2);
  EXPECT_DOUBLE_EQ(g.Config(NodeId::Grasp(1, 1)).q(2), 0.1);
  EXPECT_EQ(g.CarriedType(NodeId::Grasp(0, 0), NodeId::Putaway(0, 1)), "box");
  EXPECT_EQ(g.CarriedType(NodeId::Putaway(0, 0), NodeId::Grasp(1, 0)), "");
  EXPECT_EQ(g.CarriedType(NodeId::Start(), NodeId::Grasp(1, 0)), "");
}

}  // namespace
}  // namespace cellplan::gateway::plan
