// cellplan-gateway: the public endpoint. Plan(cell, task) streams the whole job, calling the IK,
// sequencing and path services (each possibly several replicas).
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <memory>

#include "common/rpc/service_main.h"
#include "gateway/plan_orchestrator.h"
#include "gateway/rpc_backends.h"

int main(int argc, char** argv) {
  using namespace cellplan;
  // Each Plan holds a server worker for its whole stream while its calls run on their own
  // threads, so the gateway needs more workers than cores to serve concurrent plans. Flags and
  // an explicit CELLPLAN_GATEWAY_WORKERS still win.
  setenv("CELLPLAN_GATEWAY_WORKERS", "32", /*overwrite=*/0);

  gateway::RpcBackendEndpoints endpoints{{"tcp://127.0.0.1:5601"}, {"tcp://127.0.0.1:5602"},
                                         {"tcp://127.0.0.1:5603"}};
  gateway::OrchestratorOptions options;
  std::unique_ptr<gateway::RpcBackends> backends;

  rpc::ServiceDescription description{"cellplan-gateway", "cellplan.v1.Gateway",
                                      "tcp://127.0.0.1:5600", "CELLPLAN_GATEWAY"};
  auto add_flags = [&](CLI::App& app) {
    app.add_option("--ik", endpoints.ik,
                   "IK service replicas (comma-separated endpoints or host names resolving to "
                   "several addresses)")
        ->envname("CELLPLAN_GATEWAY_IK_ENDPOINTS")->delimiter(',');
    app.add_option("--seq", endpoints.seq, "sequencing service endpoints")
        ->envname("CELLPLAN_GATEWAY_SEQ_ENDPOINTS")->delimiter(',');
    app.add_option("--path", endpoints.path, "path service replicas")
        ->envname("CELLPLAN_GATEWAY_PATH_ENDPOINTS")->delimiter(',');
    app.add_option("--ik-batch", options.ik_batch, "workpieces per IK call")
        ->envname("CELLPLAN_GATEWAY_IK_BATCH")->check(CLI::Range(1, 1000));
    app.add_option("--parallel-calls", options.max_parallel_calls,
                   "service calls in flight per plan")
        ->envname("CELLPLAN_GATEWAY_PARALLEL_CALLS")->check(CLI::Range(1, 512));
    app.add_option("--max-candidates", options.max_candidates,
                   "IK candidates per workpiece and stage given to the sequencer (0 = all)")
        ->envname("CELLPLAN_GATEWAY_MAX_CANDIDATES")->check(CLI::Range(0, 100000));
    app.add_flag("!--no-workpiece-obstacles", options.workpiece_obstacles,
                 "MEASUREMENT ONLY: plan as if the workpieces were not obstacles (what issue #15's "
                 "fidelity costs); such plans may pass through pieces");
    app.add_option("--segment-budget-ms", options.default_segment_budget_ms,
                   "path planning budget per segment when the request gives none (0 = the path "
                   "service's default)")
        ->envname("CELLPLAN_GATEWAY_SEGMENT_BUDGET_MS")->check(CLI::Range(0.0, 60000.0));
    app.add_flag("!--any-turn", options.same_turn_as_start,
                 "hand the sequencer every 2pi copy of shoulder/elbow/wrist 1/wrist 2, not only "
                 "those within half a turn of the start")
        ->envname("CELLPLAN_GATEWAY_ANY_TURN");
    app.add_option("--connectivity-rounds", options.connectivity_rounds,
                   "times the order may be chosen again because a move crosses the path "
                   "service's roadmap components, before its segments are planned (0 = no check)")
        ->envname("CELLPLAN_GATEWAY_CONNECTIVITY_ROUNDS")->check(CLI::Range(0, 100));
    app.add_option("--sequencing-budget-ms", options.default_sequencing_budget_ms,
                   "sequencer time budget when the request gives none")
        ->envname("CELLPLAN_GATEWAY_SEQUENCING_BUDGET_MS")->check(CLI::Range(1.0, 60000.0));
    app.add_option("--improve-budget-ms", options.default_improve_budget_ms,
                   "time for path-aware improvement rounds of the order while segment 0 is "
                   "planned, when the request gives none (0 = no rounds)")
        ->envname("CELLPLAN_GATEWAY_IMPROVE_BUDGET_MS")->check(CLI::Range(0.0, 10000.0));
    app.add_option("--improve-extra-candidates", options.improve_extra_candidates,
                   "per workpiece and stage, candidates an improvement round considers beyond the "
                   "order's own")
        ->envname("CELLPLAN_GATEWAY_IMPROVE_EXTRA_CANDIDATES")->check(CLI::Range(0, 64))
        ->capture_default_str();
    app.add_option("--services-curve-secret-key-file", endpoints.curve_secret_key_file,
                   "CurveZMQ towards ik, seq and path: the gateway's secret key file (the services "
                   "list its public key in their allow file)")
        ->envname("CELLPLAN_GATEWAY_SERVICES_CURVE_SECRET_KEY_FILE");
    app.add_option("--services-curve-server-key-file", endpoints.curve_server_key_file,
                   "CurveZMQ towards ik, seq and path: the services' public key file")
        ->envname("CELLPLAN_GATEWAY_SERVICES_CURVE_SERVER_KEY_FILE");
  };
  auto register_methods = [&](rpc::Server& server) {
    backends = std::make_unique<gateway::RpcBackends>(endpoints);
    server.AddStreaming<v1::PlanRequest>(
        "cellplan.v1.Gateway/Plan", [&](rpc::CallContext& ctx, const v1::PlanRequest& request) {
          // Cancelled when the client gives up (its cancel, its deadline) or is gone.
          return gateway::RunPlan(request, ctx.deadline(), *backends,
                                  [&](const v1::PlanEvent& e) { ctx.Write(e); }, options,
                                  &ctx.cancelled());
        });
  };
  return rpc::RunService(argc, argv, description, add_flags, register_methods);
}
