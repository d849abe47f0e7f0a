// cellplan-ik: grasp and put-down poses to collision-free joint configurations. The logic lives in
// cellplan_ik_lib (WorkpieceSolver); this file only wires it to the RPC server.
#include <CLI/CLI.hpp>
#include <malloc.h>

#include <memory>

#include "common/rpc/service_main.h"
#include "services/ik/lib/solve_workpieces.h"

int main(int argc, char** argv) {
  using namespace cellplan;
  // Replies are ~1 MB of small messages: keep freed memory in the heap instead of unmapping and
  // page-faulting it back on every request (perf showed the kernel at the top of a round trip).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  ik::SolverOptions options;
  size_t cache_mb = options.cache_max_bytes >> 20;
  std::unique_ptr<ik::WorkpieceSolver> solver;
  const rpc::ServiceDescription description{"cellplan-ik", "cellplan.v1.IkService",
                                            "tcp://127.0.0.1:5601", "CELLPLAN_IK"};
  return rpc::RunService(
      argc, argv, description,
      [&](CLI::App& app) {
        app.add_option("--cache-size", options.cache_capacity,
                       "distinct (robot, cell) collision models kept (LRU)")
            ->envname("CELLPLAN_IK_CACHE_SIZE")
            ->check(CLI::Range(1, 1024))
            ->capture_default_str();
        app.add_option("--cache-max-mb", cache_mb,
                       "estimated size of the cached collision models, MiB (LRU)")
            ->envname("CELLPLAN_IK_CACHE_MAX_MB")
            ->check(CLI::Range(1, 1 << 20))
            ->capture_default_str();
        app.add_option("--solve-threads", options.threads,
                       "threads working on the workpieces of one request")
            ->envname("CELLPLAN_IK_SOLVE_THREADS")
            ->check(CLI::Range(1, 256))
            ->capture_default_str();
      },
      [&](rpc::Server& server) {
        options.cache_max_bytes = cache_mb << 20;
        solver = std::make_unique<ik::WorkpieceSolver>(options);
        ik::WorkpieceSolver* s = solver.get();
        server.AddUnary<v1::SolveWorkpiecesRequest, v1::SolveWorkpiecesResponse>(
            "cellplan.v1.IkService/SolveWorkpieces",
            [s](rpc::CallContext& ctx, const v1::SolveWorkpiecesRequest& req,
                v1::SolveWorkpiecesResponse* resp) {
              ik::SolveLimits limits;
              limits.deadline = ctx.deadline();
              limits.cancel = &ctx.cancelled();
              limits.max_reply_bytes = ctx.max_payload_bytes();
              limits.memory = &ctx.memory();
              s->SolveInto(req, resp, limits);
              return Status::Ok();
            });
      });
}
