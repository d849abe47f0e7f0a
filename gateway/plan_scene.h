#pragma once
// A plan's scene: its robot and cell registered with the backends once, under their content hash,
// for as long as the plan runs; the plan's IK and path requests then name it by that hash.
#include <string>

#include "gateway/plan_orchestrator.h"

namespace cellplan::gateway {

// Thread model: immutable after construction; Fill may be called from any thread at once.
class PlanScene {
 public:
  // Hashes the scene (once per plan) and registers it, if `enabled` and the backends support it.
  PlanScene(Backends& backends, const cellplan::v1::PlanRequest& request, bool enabled);
  ~PlanScene();
  PlanScene(const PlanScene&) = delete;
  PlanScene& operator=(const PlanScene&) = delete;

  // Names the scene in a SolveWorkpieces, PlanSegment or LocateConfigs request: scene_hash when
  // registered, else the robot and cell themselves.
  template <class Request>
  void Fill(Request* request) const {
    if (registered_) {
      request->set_scene_hash(hash_);
    } else {
      *request->mutable_robot() = request_.robot();
      *request->mutable_cell() = request_.cell();
    }
  }
  bool registered() const { return registered_; }
  const std::string& hash() const { return hash_; }

 private:
  Backends& backends_;
  const cellplan::v1::PlanRequest& request_;
  std::string hash_;
  bool registered_ = false;
};

}  // namespace cellplan::gateway
