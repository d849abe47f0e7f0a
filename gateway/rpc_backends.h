#pragma once
// Backends over cellplan::rpc clients: one client per service, each spreading calls over its
// replicas; the plan's deadline is passed down as each call's deadline.
#include <memory>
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

 private:
  std::unique_ptr<rpc::Client> ik_, seq_, path_;
};

// The time left until `deadline` as a call deadline (0 = none); at least 1 ms once passed so the
// callee answers DEADLINE_EXCEEDED rather than running without a deadline.
std::chrono::milliseconds Remaining(Clock::time_point deadline);

}  // namespace cellplan::gateway
