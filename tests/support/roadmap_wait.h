#pragma once
// Waiting for a path service's roadmaps: it builds them in the background (seconds without a
// cache file), and plans made meanwhile are valid but depend on how far the build has got.
#include <chrono>
#include <string>

#include "cellplan/v1/types.pb.h"

namespace cellplan::testing {

// Polls PathService/RoadmapStatus at `path_endpoint` until every roadmap of the cell is built
// (or loaded); false if `timeout` passes first.
bool WaitRoadmapsBuilt(const std::string& path_endpoint, const v1::RobotModel& robot,
                       const v1::CellModel& cell, std::chrono::milliseconds timeout);

}  // namespace cellplan::testing
