// cellplan-path: the path-planning service. Logic lives in cellplan_path (PathService).
#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <thread>

#include <spdlog/spdlog.h>

#include "common/config/cell_file.h"
#include "common/rpc/service_main.h"
#include "services/path/lib/path_service.h"

int main(int argc, char** argv) {
  using namespace cellplan;
  path::PathServiceOptions options;
  options.cache_dir = path::DefaultCacheDir();
  std::string warm_cell;
  std::string timing = "time-optimal";
  size_t cell_cache_mb = options.max_cell_bytes >> 20;
  size_t cache_dir_mb = options.cache_dir_limits.max_bytes >> 20;
  size_t estimate_cache_mb = options.estimate_cache_bytes >> 20;
  std::unique_ptr<path::PathService> service;
  std::jthread warmer;  // declared after `service`: joined before the service goes away
  const rpc::ServiceDescription description{"cellplan-path", "cellplan.v1.PathService",
                                            "tcp://127.0.0.1:5603", "CELLPLAN_PATH"};
  return rpc::RunService(
      argc, argv, description,
      [&](CLI::App& app) {
        app.add_option("--cache-dir", options.cache_dir,
                       "roadmap cache folder (env CELLPLAN_PATH_CACHE_DIR; default "
                       "$XDG_CACHE_HOME/cellplan/roadmaps or ./.cache/roadmaps; empty = none)")
            ->capture_default_str();
        app.add_option("--roadmap-nodes", options.roadmap.num_nodes, "nodes per roadmap")
            ->envname("CELLPLAN_PATH_ROADMAP_NODES")
            ->check(CLI::Range(2, 1000000))
            ->capture_default_str();
        app.add_option("--warm-cell", warm_cell,
                       "cell file (YAML) whose roadmaps are loaded or built in the background at "
                       "start-up, so that the first requests for that cell find them")
            ->envname("CELLPLAN_PATH_WARM_CELL");
        app.add_option("--timing", timing,
                       "segment timing: time-optimal (circular blends, the default) or parabolic "
                       "(the former blend chains, for A/B benchmarks)")
            ->envname("CELLPLAN_PATH_TIMING")
            ->check(CLI::IsMember({"time-optimal", "parabolic"}))
            ->capture_default_str();
        app.add_option("--cell-cache-size", options.max_cells,
                       "cells kept with their roadmaps (LRU; an evicted cell's builds stop)")
            ->envname("CELLPLAN_PATH_CELL_CACHE_SIZE")
            ->check(CLI::Range(1, 1024))
            ->capture_default_str();
        app.add_option("--cell-cache-mb", cell_cache_mb,
                       "estimated memory of the cached cells and their roadmaps, MiB (LRU)")
            ->envname("CELLPLAN_PATH_CELL_CACHE_MB")
            ->check(CLI::Range(1, 1 << 20))
            ->capture_default_str();
        app.add_option("--cache-dir-max-mb", cache_dir_mb,
                       "roadmap files kept in the cache folder, MiB (the oldest go first)")
            ->envname("CELLPLAN_PATH_CACHE_DIR_MAX_MB")
            ->check(CLI::Range(1, 1 << 20))
            ->capture_default_str();
        app.add_option("--estimate-cache-mb", estimate_cache_mb,
                       "EstimateMoves' roadmap links and cruise times kept between calls, MiB per "
                       "LRU (two); 0 = none, every call links its configurations again (A/B)")
            ->envname("CELLPLAN_PATH_ESTIMATE_CACHE_MB")
            ->check(CLI::Range(0, 1 << 16))
            ->capture_default_str();
        app.add_option("--bump-candidates", options.bump_candidates,
                       "offsets the bump-detour search draws for a blocked straight move "
                       "(bump_detour.h); 0 = off, the roadmap answers (A/B)")
            ->envname("CELLPLAN_PATH_BUMP_CANDIDATES")
            ->check(CLI::Range(0, 10000))
            ->capture_default_str();
        app.add_option("--segment-workers", options.segment_workers,
                       "segments of one PlanSegments request planned at once")
            ->envname("CELLPLAN_PATH_SEGMENT_WORKERS")
            ->check(CLI::Range(1, 256))
            ->capture_default_str();
      },
      [&](rpc::Server& server) {
        options.timing = timing == "parabolic" ? path::TimingMethod::kParabolicBlends
                                               : path::TimingMethod::kTimeOptimal;
        options.memory = server.memory_budget();
        options.max_cell_bytes = cell_cache_mb << 20;
        options.cache_dir_limits.max_bytes = cache_dir_mb << 20;
        options.estimate_cache_bytes = estimate_cache_mb << 20;
        service = std::make_unique<path::PathService>(options);
        path::PathService* svc = service.get();
        if (!warm_cell.empty()) {
          // Off the start-up path: parsing the cell and its IK seeds takes a moment; requests that
          // arrive meanwhile are answered directly or by RRTConnect.
          warmer = std::jthread([svc, file = warm_cell] {
            try {
              const config::CellFile cell = config::LoadCellFile(file);
              v1::RoadmapStatusRequest req;
              *req.mutable_robot() = cell.robot;
              *req.mutable_cell() = cell.cell;
              const v1::RoadmapStatusResponse st = svc->RoadmapStatus(req);
              spdlog::info("warm cell {}: {} roadmaps started (cell hash {})", file,
                           st.roadmaps_size(), st.cell_hash().substr(0, 12));
            } catch (const std::exception& e) {
              spdlog::warn("warm cell {}: not loaded: {}", file, e.what());
            }
          });
        }
        server.AddUnary<v1::PlanSegmentRequest, v1::PlanSegmentResponse>(
            "cellplan.v1.PathService/PlanSegment",
            [svc](rpc::CallContext& ctx, const v1::PlanSegmentRequest& req,
                  v1::PlanSegmentResponse* resp) {
              *resp = svc->PlanSegment(req, ctx.deadline(), &ctx.cancelled());
              return Status::Ok();
            });
        server.AddStreaming<v1::PlanSegmentsRequest>(
            "cellplan.v1.PathService/PlanSegments",
            [svc](rpc::CallContext& ctx, const v1::PlanSegmentsRequest& req) {
              svc->PlanSegments(req, [&ctx](const v1::PlanSegmentsItem& item) { ctx.Write(item); },
                                ctx.deadline(), &ctx.cancelled());
              return Status::Ok();
            });
        server.AddUnary<v1::EstimateMovesRequest, v1::EstimateMovesResponse>(
            "cellplan.v1.PathService/EstimateMoves",
            [svc](rpc::CallContext& ctx, const v1::EstimateMovesRequest& req,
                  v1::EstimateMovesResponse* resp) {
              *resp = svc->EstimateMoves(req, ctx.deadline());
              return Status::Ok();
            });
        server.AddUnary<v1::LocateConfigsRequest, v1::LocateConfigsResponse>(
            "cellplan.v1.PathService/LocateConfigs",
            [svc](rpc::CallContext& ctx, const v1::LocateConfigsRequest& req,
                  v1::LocateConfigsResponse* resp) {
              *resp = svc->LocateConfigs(req, ctx.deadline());
              return Status::Ok();
            });
        server.AddUnary<v1::RoadmapStatusRequest, v1::RoadmapStatusResponse>(
            "cellplan.v1.PathService/RoadmapStatus",
            [svc](rpc::CallContext&, const v1::RoadmapStatusRequest& req,
                  v1::RoadmapStatusResponse* resp) {
              *resp = svc->RoadmapStatus(req);
              return Status::Ok();
            });
      });
}
