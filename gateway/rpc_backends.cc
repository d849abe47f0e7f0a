#include "gateway/rpc_backends.h"

namespace cellplan::gateway {
namespace {

std::unique_ptr<rpc::Client> MakeClient(const std::vector<std::string>& endpoints,
                                        const RpcBackendEndpoints& e) {
  rpc::ClientOptions o;
  o.endpoints = endpoints;
  o.curve_secret_key_file = e.curve_secret_key_file;
  o.curve_server_key_file = e.curve_server_key_file;
  return std::make_unique<rpc::Client>(o);
}

rpc::CallOptions Options(Clock::time_point deadline) {
  rpc::CallOptions o;
  o.deadline = Remaining(deadline);
  o.idempotent = true;  // every gateway call is a pure function of its request
  return o;
}

}  // namespace

std::chrono::milliseconds Remaining(Clock::time_point deadline) {
  if (deadline == Clock::time_point::max()) return std::chrono::milliseconds(0);
  auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
  return std::max(left, std::chrono::milliseconds(1));
}

RpcBackends::RpcBackends(const RpcBackendEndpoints& e)
    : ik_(MakeClient(e.ik, e)), seq_(MakeClient(e.seq, e)), path_(MakeClient(e.path, e)) {}

Status RpcBackends::SolveWorkpieces(const cellplan::v1::SolveWorkpiecesRequest& request,
                                    cellplan::v1::SolveWorkpiecesResponse* response,
                                    Clock::time_point deadline) {
  return ik_->Call("cellplan.v1.IkService/SolveWorkpieces", request, response, Options(deadline));
}

Status RpcBackends::Sequence(const cellplan::v1::SequenceRequest& request,
                             cellplan::v1::SequenceResponse* response, Clock::time_point deadline) {
  return seq_->Call("cellplan.v1.SequencingService/Sequence", request, response, Options(deadline));
}

Status RpcBackends::PlanSegment(const cellplan::v1::PlanSegmentRequest& request,
                                cellplan::v1::PlanSegmentResponse* response,
                                Clock::time_point deadline) {
  return path_->Call("cellplan.v1.PathService/PlanSegment", request, response, Options(deadline));
}

Status RpcBackends::LocateConfigs(const cellplan::v1::LocateConfigsRequest& request,
                                  cellplan::v1::LocateConfigsResponse* response,
                                  Clock::time_point deadline) {
  return path_->Call("cellplan.v1.PathService/LocateConfigs", request, response, Options(deadline));
}

}  // namespace cellplan::gateway
