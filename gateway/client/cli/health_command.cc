#include "gateway/client/cli/health_command.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <vector>

#include "cellplan/v1/health.pb.h"
#include "common/rpc/client.h"
#include "gateway/client/cli/exit_status.h"

namespace cellplan::client::cli {

int RunHealth(const std::string& endpoint, const std::string& service, int timeout_ms,
              const CurveArgs& curve) {
  std::vector<std::string> names;
  if (service.empty()) {
    names = {"cellplan.v1.Gateway", "cellplan.v1.IkService", "cellplan.v1.SequencingService",
             "cellplan.v1.PathService"};
  } else {
    names = {service.find('.') == std::string::npos ? "cellplan.v1." + service : service};
  }
  rpc::ClientOptions co;
  co.endpoints = {endpoint};
  co.max_attempts = 1;
  co.unavailable_after = std::chrono::milliseconds(timeout_ms);
  curve.Apply(&co);
  try {
    rpc::Client client(co);
    Status last;
    for (const auto& name : names) {
      v1::HealthRequest req;
      v1::HealthResponse resp;
      rpc::CallOptions call;
      call.deadline = std::chrono::milliseconds(timeout_ms);
      call.idempotent = true;
      last = client.Call(name + "/Health", req, &resp, call);
      if (last.code == StatusCode::kUnavailable || last.code == StatusCode::kDeadlineExceeded) break;
      if (!last.ok()) continue;  // another service lives there: try the next name
      std::printf("%s at %s: %s (version %s, up %.1f s, %u in flight, %u workers)\n",
                  resp.service().empty() ? name.c_str() : resp.service().c_str(), endpoint.c_str(),
                  v1::HealthResponse::ServingStatus_Name(resp.status()).c_str(),
                  resp.version().c_str(), resp.uptime_s(), resp.in_flight(), resp.workers());
      return resp.status() == v1::HealthResponse::SERVING ? kExitOk : kExitOther;
    }
    std::fprintf(stderr, "cellplan: %s: not healthy: %s\n", endpoint.c_str(), last.ToString().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cellplan: %s: %s\n", endpoint.c_str(), e.what());
  }
  return kExitOther;
}

}  // namespace cellplan::client::cli
