// The CTest fixture every cluster test requires (FIXTURES_SETUP e2e_roadmaps): builds the demo
// cell's roadmaps, and the capsule test cell's, into the e2e clusters' shared roadmap cache once,
// before any of them runs. Without it, whichever cluster test ran first on a fresh clone planned
// while its path replicas were still building the real UR5's roadmaps on the two cores, so its
// segments timed out (three replicas, each building its own).
#include <gtest/gtest.h>

#include <chrono>

#include "tests/e2e/cluster.h"

namespace cellplan::e2e {
namespace {

TEST(E2eRoadmapCache, DemoAndCapsuleCellRoadmapsAreBuilt) {
  Cluster cluster;
  ASSERT_TRUE(cluster.started()) << cluster.launch_log();
  EXPECT_TRUE(cluster.WaitRoadmapsBuilt(std::chrono::minutes(8)));
  EXPECT_TRUE(cluster.WaitRoadmapsBuilt(std::chrono::minutes(5),
                                        SourceDir() + "/tests/data/cells/demo_capsules.yaml"));
}

}  // namespace
}  // namespace cellplan::e2e
