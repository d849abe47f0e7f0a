#include "tests/support/roadmap_wait.h"

#include <thread>

#include "cellplan/v1/path.pb.h"
#include "common/rpc/client.h"

namespace cellplan::testing {

bool WaitRoadmapsBuilt(const std::string& path_endpoint, const v1::RobotModel& robot,
                       const v1::CellModel& cell, std::chrono::milliseconds timeout) {
  v1::RoadmapStatusRequest req;
  *req.mutable_robot() = robot;
  *req.mutable_cell() = cell;
  rpc::Client client({.endpoints = {path_endpoint}});
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    v1::RoadmapStatusResponse st;
    rpc::CallOptions o;
    o.deadline = std::chrono::milliseconds(5000);
    bool built = client.Call("cellplan.v1.PathService/RoadmapStatus", req, &st, o).ok() &&
                 st.roadmaps_size() > 0;
    for (const auto& r : st.roadmaps()) built &= r.built();
    if (built) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return false;
}

}  // namespace cellplan::testing
