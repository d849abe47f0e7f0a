#pragma once
// The path service without sockets: cells (scenes) cached by content hash in a bounded LRU (one
// CollisionModel each; an evicted cell's background builds are cancelled), one roadmap per (cell,
// context) built in the background at first use and persisted in the cache directory (bounded
// too), and the methods on protobuf messages. Thread-safe.
//
// Scenes: a request carries its robot and cell, or names them by scene_hash alone; a scene that is
// not cached is answered with scene = SCENE_UNKNOWN and nothing else (see types.proto).
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "cellplan/v1/path.pb.h"
#include "common/limits/memory_budget.h"
#include "common/status/status.h"
#include "services/path/lib/cache_dir.h"
#include "services/path/lib/estimate_cache.h"
#include "services/path/lib/roadmap.h"
#include "services/path/lib/segment_planner.h"
#include "services/path/lib/time_parameterization.h"

namespace cellplan::path {

struct PathServiceOptions {
  std::string cache_dir = ".cache/roadmaps";  // empty: no persistence
  RoadmapOptions roadmap;                     // seeds are added per cell (top-down IK above obstacles)
  bool task_seeds = true;
  int max_task_seeds = 600;
  int segment_workers = 2;  // PlanSegments: segments planned at once per request
  // How segments are timed (and what smoothing minimises); the parabolic blends are kept for A/B
  // benchmarks (cellplan-path --timing parabolic).
  TimingMethod timing = TimingMethod::kTimeOptimal;
  // Cells and roadmaps are kept only while their estimates fit this budget (null = unaccounted):
  // a cell that does not fit is refused with RESOURCE_EXHAUSTED, a roadmap that does not fit is
  // not built (its segments are planned directly or by RRTConnect).
  std::shared_ptr<limits::MemoryBudget> memory;
  size_t max_cells = 4;     // cells kept (LRU) ...
  size_t max_cell_bytes = size_t{1} << 30;  // ... and their estimated size with their roadmaps
  CacheDirLimits cache_dir_limits;          // the roadmap files kept in cache_dir
  // EstimateMoves' links and cruise times kept between calls (EstimateCache), bytes per LRU;
  // 0 = none (each call links its configurations again; kept for A/B benchmarks). Reserved
  // against `memory` (both LRUs) when the service starts; if that does not fit, none.
  size_t estimate_cache_bytes = size_t{32} << 20;
  // SegmentRequest::bump_candidates of every segment: the bump-detour search's draws for a blocked
  // straight move; 0 = off (the roadmap answers; kept for A/B benchmarks).
  int bump_candidates = SegmentRequest{}.bump_candidates;
};

// What the cell cache holds now (for tests and the memory account).
struct CellCacheStats {
  size_t cells = 0, bytes = 0, evictions = 0;
};

// Default cache folder: $CELLPLAN_PATH_CACHE_DIR, else $XDG_CACHE_HOME/cellplan/roadmaps, else
// ./.cache/roadmaps.
std::string DefaultCacheDir();

// Caps of one request (documented in proto/cellplan/v1/path.proto); over one is RESOURCE_EXHAUSTED.
inline constexpr int kMaxLocateConfigs = 10000;
inline constexpr int kMaxEstimateConfigs = 10000;
inline constexpr int kMaxEstimateMoves = 200000;
inline constexpr int kMaxPlanSegments = 1000;  // segments of one PlanSegments request

class PathService {
 public:
  explicit PathService(PathServiceOptions options);
  ~PathService();  // stops and joins background builds
  PathService(const PathService&) = delete;
  PathService& operator=(const PathService&) = delete;

  // `deadline`: the caller's; the segment budget is cut to fit. The response's outcome says what
  // became of the segment (no path is an outcome, not an error). Throws StatusError for bad input
  // (INVALID_ARGUMENT naming the field; a options.time_budget_ms that is NaN, infinite, negative
  // or above limits::kMaxBudgetMs too, 0 = kDefaultBudgetMs) and DEADLINE_EXCEEDED if `deadline`
  // passed before planning. `cancel` raised (the caller gave up): planning stops with StatusError
  // CANCELLED.
  v1::PlanSegmentResponse PlanSegment(
      const v1::PlanSegmentRequest& request,
      std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max(),
      const std::atomic<bool>* cancel = nullptr);

  // Calls `emit` (from worker threads, one call at a time) with each segment as it is done. Bad
  // segments are items with ok = false; a bad robot or cell fails the whole call (thrown).
  void PlanSegments(const v1::PlanSegmentsRequest& request,
                    const std::function<void(const v1::PlanSegmentsItem&)>& emit,
                    std::chrono::steady_clock::time_point deadline =
                        std::chrono::steady_clock::time_point::max(),
                    const std::atomic<bool>* cancel = nullptr);

  // Where each configuration joins the context's roadmap (see LocateConfigsRequest). Starts the
  // build if need be and answers LOCATION_UNKNOWN until it is complete. Throws StatusError:
  // INVALID_ARGUMENT naming the field (a config of the wrong size or not finite, an unknown
  // workpiece type), RESOURCE_EXHAUSTED for more than kMaxLocateConfigs configs.
  // DEADLINE_EXCEEDED once `deadline` passes between two configurations.
  v1::LocateConfigsResponse LocateConfigs(
      const v1::LocateConfigsRequest& request,
      std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max());

  // Execution-time estimates of moves (see EstimateMovesRequest; MoveEstimator). Starts the build
  // if need be and answers ESTIMATE_UNKNOWN until it is complete. Throws StatusError:
  // INVALID_ARGUMENT naming the field (a bad config, an index out of range, an unknown workpiece
  // type, more than kMaxEstimateConfigs configs or kMaxEstimateMoves moves, a config outside the
  // limits or in collision); DEADLINE_EXCEEDED once `deadline` passes.
  v1::EstimateMovesResponse EstimateMoves(
      const v1::EstimateMovesRequest& request,
      std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max());

  // Starts the builds of every context of the cell (empty and each workpiece type) and reports.
  v1::RoadmapStatusResponse RoadmapStatus(const v1::RoadmapStatusRequest& request);

  CellCacheStats cell_cache() const;
  // EstimateMoves' cache between calls (links, cruise times); zeros without one.
  cache::LruStats estimate_links_stats() const;
  cache::LruStats estimate_times_stats() const;

  // For tests and benchmarks: blocks until the context's roadmap is fully built (started if need
  // be). Context: "empty" or "holding:<type>". False on timeout or if the cell is evicted.
  bool WaitUntilBuilt(const v1::RobotModel& robot, const v1::CellModel& cell,
                      const std::string& context, std::chrono::milliseconds timeout);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellplan::path
