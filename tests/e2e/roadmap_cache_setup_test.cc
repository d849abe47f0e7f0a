// The CTest fixture every cluster test requires (FIXTURES_SETUP e2e_roadmaps): builds the demo
// cell's roadmaps, the capsule test cell's and the UR10 test cell's, into the e2e clusters' shared roadmap cache once,
// before any of them runs. Without it, whichever cluster test ran first on a fresh clone planned
// while its path replicas were still building the real UR5's roadmaps on the two cores, so its
// segments timed out (three replicas, each building its own).
#include <gtest/gtest.h>

#include <chrono>

#include "tests/e2e/cluster.h"
#include "tests/e2e/ur10_cluster.h"

namespace cellplan::e2e {
namespace {

TEST(E2eRoadmapCache, DemoAndCapsuleCellRoadmapsAreBuilt) {
  Cluster cluster;
  ASSERT_TRUE(cluster.started()) << cluster.launch_log();
  EXPECT_TRUE(cluster.WaitRoadmapsBuilt(std::chrono::minutes(8)));
  EXPECT_TRUE(cluster.WaitRoadmapsBuilt(std::chrono::minutes(5),
                                        SourceDir() + "/tests/data/cells/demo_capsules.yaml"));
}

// The UR10 cell's (issue 12), on a cluster like ur10_e2e_test's: its node count, its warm cell.
TEST(E2eRoadmapCache, Ur10CellRoadmapsAreBuilt) {
  Cluster cluster("", Ur10ClusterEnv());
  ASSERT_TRUE(cluster.started()) << cluster.launch_log();
  EXPECT_TRUE(cluster.WaitRoadmapsBuilt(std::chrono::minutes(5), Ur10Cell()));
}

}  // namespace
}  // namespace cellplan::e2e
