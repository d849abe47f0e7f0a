#include "gateway/rpc_backends.h"

namespace cellplan::gateway {
namespace {

namespace pb = cellplan::v1;

std::unique_ptr<rpc::Client> MakeClient(const std::vector<std::string>& endpoints,
                                        const RpcBackendEndpoints& e) {
  rpc::ClientOptions o;
  o.endpoints = endpoints;
  o.curve_secret_key_file = e.curve_secret_key_file;
  o.curve_server_key_file = e.curve_server_key_file;
  return std::make_unique<rpc::Client>(o);
}

}  // namespace

rpc::CallOptions RpcBackends::Options(Clock::time_point deadline) const {
  rpc::CallOptions o;
  o.deadline = Remaining(deadline);
  o.idempotent = true;  // every gateway call is a pure function of its request
  o.cancel = cancel_;
  return o;
}

std::chrono::milliseconds Remaining(Clock::time_point deadline) {
  if (deadline == Clock::time_point::max()) return std::chrono::milliseconds(0);
  auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
  return std::max(left, std::chrono::milliseconds(1));
}

RpcBackends::RpcBackends(const RpcBackendEndpoints& e) : shared_(std::make_shared<Shared>()) {
  shared_->ik = MakeClient(e.ik, e);
  shared_->seq = MakeClient(e.seq, e);
  shared_->path = MakeClient(e.path, e);
}

std::unique_ptr<Backends> RpcBackends::WithCancel(const std::atomic<bool>* cancel) {
  return std::unique_ptr<Backends>(new RpcBackends(shared_, cancel));
}

void RpcBackends::Count(size_t bytes, bool carries_scene) {
  shared_->calls.fetch_add(1, std::memory_order_relaxed);
  shared_->request_bytes.fetch_add(bytes, std::memory_order_relaxed);
  if (carries_scene) shared_->scene_requests.fetch_add(1, std::memory_order_relaxed);
}

template <class Req, class Resp>
Status RpcBackends::CallWithScene(rpc::Client& client, const std::string& method,
                                  const Req& request, Resp* response, Clock::time_point deadline) {
  const bool carries = request.has_robot() || request.has_cell();
  Count(request.ByteSizeLong(), carries);
  Status s = client.Call(method, request, response, Options(deadline));
  if (!s.ok() || response->scene() != pb::SCENE_UNKNOWN) return s;
  shared_->scene_unknown.fetch_add(1, std::memory_order_relaxed);
  std::shared_ptr<const Scene> scene;
  {
    std::lock_guard lock(shared_->scenes_mu);
    const auto it = shared_->scenes.find(request.scene_hash());
    if (it != shared_->scenes.end()) scene = it->second;
  }
  if (carries || !scene) {
    return {StatusCode::kInternal,
            method + " answered SCENE_UNKNOWN for scene " + request.scene_hash() +
                (carries ? " although the request carried it" : ", which no plan registered"),
            "scene_hash"};
  }
  Req full = request;
  *full.mutable_robot() = scene->robot;
  *full.mutable_cell() = scene->cell;
  response->Clear();
  Count(full.ByteSizeLong(), true);
  s = client.Call(method, full, response, Options(deadline));
  if (s.ok() && response->scene() == pb::SCENE_UNKNOWN) {
    return {StatusCode::kInternal, method + " answered SCENE_UNKNOWN to a request carrying the scene",
            "scene_hash"};
  }
  return s;
}

bool RpcBackends::RegisterScene(const std::string& hash, const pb::RobotModel& robot,
                                const pb::CellModel& cell) {
  std::lock_guard lock(shared_->scenes_mu);
  auto& slot = shared_->scenes[hash];
  if (!slot) {
    slot = std::make_shared<Scene>();
    slot->robot = robot;
    slot->cell = cell;
  }
  ++slot->plans;
  return true;
}

void RpcBackends::UnregisterScene(const std::string& hash) {
  std::lock_guard lock(shared_->scenes_mu);
  const auto it = shared_->scenes.find(hash);
  if (it != shared_->scenes.end() && --it->second->plans <= 0) shared_->scenes.erase(it);
}

BackendTraffic RpcBackends::traffic() const {
  return {shared_->calls.load(), shared_->request_bytes.load(), shared_->scene_requests.load(),
          shared_->scene_unknown.load()};
}

Status RpcBackends::SolveWorkpieces(const pb::SolveWorkpiecesRequest& request,
                                    pb::SolveWorkpiecesResponse* response,
                                    Clock::time_point deadline) {
  return CallWithScene(*shared_->ik, "cellplan.v1.IkService/SolveWorkpieces", request, response, deadline);
}

Status RpcBackends::Sequence(const pb::SequenceRequest& request, pb::SequenceResponse* response,
                             Clock::time_point deadline) {
  Count(request.ByteSizeLong(), false);
  return shared_->seq->Call("cellplan.v1.SequencingService/Sequence", request, response, Options(deadline));
}

Status RpcBackends::PlanSegment(const pb::PlanSegmentRequest& request,
                                pb::PlanSegmentResponse* response, Clock::time_point deadline) {
  return CallWithScene(*shared_->path, "cellplan.v1.PathService/PlanSegment", request, response, deadline);
}

Status RpcBackends::LocateConfigs(const pb::LocateConfigsRequest& request,
                                  pb::LocateConfigsResponse* response,
                                  Clock::time_point deadline) {
  return CallWithScene(*shared_->path, "cellplan.v1.PathService/LocateConfigs", request, response, deadline);
}

// EstimateMovesRequest always carries its robot and cell (it has no scene_hash).
Status RpcBackends::EstimateMoves(const pb::EstimateMovesRequest& request,
                                  pb::EstimateMovesResponse* response, Clock::time_point deadline) {
  Count(request.ByteSizeLong(), true);
  return shared_->path->Call("cellplan.v1.PathService/EstimateMoves", request, response,
                             Options(deadline));
}

}  // namespace cellplan::gateway
