#pragma once
// Issue 12's second robot: the UR10 test cell (tests/data/cells/ur10_cell.yaml) and the cluster it
// is planned on. The UR10's roadmaps take ~2.5 min at the default 1,500 nodes on the loaded 2-core
// machine (the UR5's ~1 min), so its cluster builds smaller ones; it warms the UR10 cell instead of
// the demo cell, so that its other node count never rewrites the demo cell's cached roadmaps
// (a cache file is per cell and context; options that differ are rebuilt).
#include <map>
#include <string>

#include "tests/e2e/cluster.h"

namespace cellplan::e2e {

inline constexpr int kUr10RoadmapNodes = 600;

inline std::string Ur10Cell() { return SourceDir() + "/tests/data/cells/ur10_cell.yaml"; }

inline std::map<std::string, std::string> Ur10ClusterEnv() {
  return {{"CELLPLAN_PATH_WARM_CELL", Ur10Cell()},
          {"CELLPLAN_PATH_ROADMAP_NODES", std::to_string(kUr10RoadmapNodes)}};
}

}  // namespace cellplan::e2e
