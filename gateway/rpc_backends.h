#pragma once
// Backends over cellplan::rpc clients: one client per service, each spreading calls over its
// replicas; the plan's deadline is passed down as each call's deadline.
//
// Scenes: a plan registers its robot and cell (RegisterScene) and its requests name them by
// scene_hash alone. A replica that lacks the scene (new, restarted, or it evicted it) answers
// SCENE_UNKNOWN; the call is then sent again once with the robot and cell, and that replica knows
// the scene from then on. No replica is preferred for it, so a failover costs nothing extra.
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/rpc/client.h"
#include "gateway/plan_orchestrator.h"

namespace cellplan::gateway {

struct RpcBackendEndpoints {
  std::vector<std::string> ik, seq, path;  // each entry may itself be a comma-separated list
  // CurveZMQ towards the services: the gateway's secret key and the services' public key.
  std::string curve_secret_key_file, curve_server_key_file;
};

// What went over the wire to the services (requests only), since construction.
struct BackendTraffic {
  uint64_t calls = 0;
  uint64_t request_bytes = 0;
  uint64_t scene_requests = 0;  // requests that carried the robot and cell
  uint64_t scene_unknown = 0;   // SCENE_UNKNOWN answers (each followed by one resend)
};

class RpcBackends : public Backends {
 public:
  explicit RpcBackends(const RpcBackendEndpoints& endpoints);
  Status SolveWorkpieces(const cellplan::v1::SolveWorkpiecesRequest& request,
                         cellplan::v1::SolveWorkpiecesResponse* response,
                         Clock::time_point deadline) override;
  Status Sequence(const cellplan::v1::SequenceRequest& request,
                  cellplan::v1::SequenceResponse* response, Clock::time_point deadline) override;
  Status PlanSegment(const cellplan::v1::PlanSegmentRequest& request,
                     cellplan::v1::PlanSegmentResponse* response,
                     Clock::time_point deadline) override;
  Status LocateConfigs(const cellplan::v1::LocateConfigsRequest& request,
                       cellplan::v1::LocateConfigsResponse* response,
                       Clock::time_point deadline) override;
  Status EstimateMoves(const cellplan::v1::EstimateMovesRequest& request,
                       cellplan::v1::EstimateMovesResponse* response,
                       Clock::time_point deadline) override;
  bool RegisterScene(const std::string& hash, const cellplan::v1::RobotModel& robot,
                     const cellplan::v1::CellModel& cell) override;
  void UnregisterScene(const std::string& hash) override;
  // Calls through the view pass `cancel` to rpc::Client (CallOptions::cancel).
  std::unique_ptr<Backends> WithCancel(const std::atomic<bool>* cancel) override;

  BackendTraffic traffic() const;

 private:
  struct Scene {
    cellplan::v1::RobotModel robot;
    cellplan::v1::CellModel cell;
    int plans = 0;  // registrations not yet undone
  };
  // The clients, the registered scenes and the counters: shared by the views (WithCancel).
  struct Shared {
    std::unique_ptr<rpc::Client> ik, seq, path;
    std::mutex scenes_mu;
    std::map<std::string, std::shared_ptr<Scene>> scenes;  // guarded by scenes_mu
    std::atomic<uint64_t> calls{0}, request_bytes{0}, scene_requests{0}, scene_unknown{0};
  };
  RpcBackends(std::shared_ptr<Shared> shared, const std::atomic<bool>* cancel)
      : shared_(std::move(shared)), cancel_(cancel) {}
  template <class Req, class Resp>
  Status CallWithScene(rpc::Client& client, const std::string& method, const Req& request,
                       Resp* response, Clock::time_point deadline);
  void Count(size_t bytes, bool carries_scene);
  rpc::CallOptions Options(Clock::time_point deadline) const;

  std::shared_ptr<Shared> shared_;
  const std::atomic<bool>* cancel_ = nullptr;
};

// The time left until `deadline` as a call deadline (0 = none); at least 1 ms once passed so the
// callee answers DEADLINE_EXCEEDED rather than running without a deadline.
std::chrono::milliseconds Remaining(Clock::time_point deadline);

}  // namespace cellplan::gateway
