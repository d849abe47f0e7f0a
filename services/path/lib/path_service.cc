#include "services/path/lib/path_service.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <random>

#include <sys/resource.h>
#include <unistd.h>
#include <thread>

#include "common/cache/lru_cache.h"
#include "common/collision/collision_model.h"
#include "common/concurrency/task_pool.h"
#include "services/path/lib/linear_move.h"
#include "services/path/lib/move_estimator.h"
#include "common/config/cell_file.h"
#include "common/config/scene.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "common/limits/budget_check.h"
#include "services/path/lib/query_world.h"
#include "services/path/lib/segment_planner.h"
#include "services/path/lib/task_seeds.h"

namespace cellplan::path {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::string ContextName(const std::string& holding) {
  return holding.empty() ? "empty" : "holding:" + holding;
}

std::string HoldingOf(const std::string& context) {
  return context.rfind("holding:", 0) == 0 ? context.substr(8) : "";
}

std::string FileSafe(std::string s) {
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return s;
}

struct RoadmapEntry {
  std::string context;
  std::string cache_file;
  std::string cache_dir;
  CacheDirLimits cache_dir_limits;
  PlanningSpace space;
  RoadmapOptions options;
  // When set, Build fills options.seeds with TopDownSeeds first (owned by the CellEntry).
  const kinematics::RobotModel* seed_robot = nullptr;
  const collision::CellModel* seed_cell = nullptr;
  int max_task_seeds = 0;
  std::atomic<bool> stop{false};
  std::thread builder;
  std::mutex mu;
  std::condition_variable cv;
  std::unique_ptr<Roadmap> roadmap;          // guarded by mu until published
  std::atomic<const Roadmap*> ready{nullptr};  // set once phase 1 is done (or loaded)
  uint64_t fingerprint = 0;  // of the options incl. task seeds: equal roadmaps, equal labels
  bool built = false;
  bool loaded_from_cache = false;
  double build_ms = 0;
  std::string note;
  limits::Reservation memory;  // the roadmap's estimated size, held while the entry lives

  ~RoadmapEntry() {
    stop = true;
    if (builder.joinable()) builder.join();
  }
};

struct CellEntry {
  std::string hash;
  kinematics::RobotModel robot;
  collision::CellModel cell;
  std::unique_ptr<collision::CollisionModel> model;
  std::mutex mu;
  limits::Reservation memory;  // the parsed cell's estimated size (the process's memory budget)
  // Destroyed first (declared last): joins the builders, which use the fields above.
  std::map<std::string, std::unique_ptr<RoadmapEntry>> roadmaps;  // guarded by mu
  bool evicted = false;  // guarded by mu: builds cancelled, no new ones started

  // Evicted from the cache: stop the builds now rather than when the last request lets go.
  void Cancel() {
    std::lock_guard lock(mu);
    evicted = true;
    for (auto& [context, e] : roadmaps) {
      std::lock_guard entry_lock(e->mu);  // so that WaitUntilBuilt sees it
      e->stop = true;
      e->cv.notify_all();
    }
  }
};

// A parsed cell and its collision model take a few times the message (meshes become BVHs); an
// estimate reserved against the process's memory budget.
uint64_t EstimateCellBytes(const v1::RobotModel& robot, const v1::CellModel& cell) {
  return limits::SatAdd(limits::SatMul(robot.ByteSizeLong() + cell.ByteSizeLong(), 8), 256u << 10);
}

// Nodes (configuration, label, bookkeeping) and k-nearest edges stored both ways; reserved against
// the memory budget before a roadmap is built.
uint64_t EstimateRoadmapBytes(const RoadmapOptions& o) {
  const uint64_t per_node = kDof * sizeof(double) + 64 + 2ull * o.k_neighbors * 16;
  return limits::SatMul(static_cast<uint64_t>(std::max(0, o.num_nodes)), per_node);
}

// Estimated memory of a cell with a roadmap per context, for the cache's byte bound: messages and
// collision model a few times the wire bytes, each roadmap about 1 KiB per node (configuration,
// k edges each way, labels).
size_t EstimatedCellBytes(const v1::RobotModel& robot, const v1::CellModel& cell,
                          const RoadmapOptions& roadmap) {
  const size_t contexts = 1 + static_cast<size_t>(cell.workpiece_types_size());
  const size_t per_node = sizeof(Joints) + 2 * static_cast<size_t>(roadmap.k_neighbors) * 48 + 64;
  return (size_t{256} << 10) + 4 * (robot.ByteSizeLong() + cell.ByteSizeLong()) +
         contexts * static_cast<size_t>(std::max(0, roadmap.num_nodes)) * per_node;
}

PlanningSpace SpaceFor(const CellEntry& c, const std::string& holding) {
  PlanningSpace s;
  s.lower = c.robot.lower;
  s.upper = c.robot.upper;
  s.v_max = c.robot.v_max;
  s.a_max = c.robot.a_max;
  const collision::CollisionModel* model = c.model.get();
  s.check = [model, holding](const Joints& q) {
    // Empty-handed moves carry the fingers at the release width (issue #15): the gripper opens
    // fully only for a grasp, which IK checks.
    collision::CheckOptions o;
    o.holding = holding;
    o.released = holding.empty();
    const collision::CollisionResult r = model->Check(q, o);
    return r.in_collision ? StateCheck{false, r.body_a, r.body_b} : StateCheck{};
  };
  const kinematics::RobotModel* robot = &c.robot;
  s.tcp = [robot](const Joints& q) {
    return Eigen::Vector3d(kinematics::ForwardKinematics(*robot, q).translation());
  };
  return s;
}

void Build(RoadmapEntry* e, std::string hash) {
  // Background work: requests (answered directly or by RRTConnect meanwhile) get the CPU first.
  // Linux: the nice value of this thread only.
  ::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), 10);
  const Clock::time_point t0 = Clock::now();
  if (e->seed_robot) {
    e->options.seeds = TopDownSeeds(*e->seed_robot, *e->seed_cell, e->max_task_seeds, e->options.seed);
  }
  const RoadmapKey key{hash, e->context, e->options.Fingerprint()};
  {
    std::lock_guard lock(e->mu);
    e->fingerprint = key.options_fingerprint;
  }
  std::string why;
  std::unique_ptr<Roadmap> rm;
  if (!e->cache_file.empty()) rm = Roadmap::Load(e->cache_file, key, e->options, &why);
  if (rm) {
    std::lock_guard lock(e->mu);
    e->roadmap = std::move(rm);
    e->ready = e->roadmap.get();
    e->built = e->loaded_from_cache = true;
    e->build_ms = MsSince(t0);
    e->note = "loaded";
    e->cv.notify_all();
    spdlog::info("roadmap {} {}: loaded from {}", hash.substr(0, 12), e->context, e->cache_file);
    return;
  }
  if (!e->cache_file.empty()) {
    spdlog::info("roadmap {} {}: building ({})", hash.substr(0, 12), e->context, why);
  }
  rm = Roadmap::Sample(e->space, e->options, &e->stop);
  if (!rm) return;
  {
    std::lock_guard lock(e->mu);
    e->roadmap = std::move(rm);
    e->ready = e->roadmap.get();
    e->note = "rebuilt: " + why;
  }
  const bool done = e->roadmap->ValidateAllEdges(e->space, &e->stop);
  if (!done) return;
  std::string save_error;
  if (!e->cache_file.empty()) {
    if (e->roadmap->Save(e->cache_file, key, &save_error)) {
      BoundCacheDir(e->cache_dir, e->cache_file, e->cache_dir_limits);
    } else {
      spdlog::warn("roadmap {}: not saved: {}", e->context, save_error);
    }
  }
  std::lock_guard lock(e->mu);
  e->built = true;
  e->build_ms = MsSince(t0);
  e->cv.notify_all();
  const RoadmapStats st = e->roadmap->Stats();
  spdlog::info("roadmap {} {}: built, {} nodes, {} edges, {} components in {:.0f} ms",
               hash.substr(0, 12), e->context, st.nodes, st.edges, st.components, e->build_ms);
}

}  // namespace

std::string DefaultCacheDir() {
  if (const char* d = std::getenv("CELLPLAN_PATH_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) {
    return std::string(x) + "/cellplan/roadmaps";
  }
  return ".cache/roadmaps";
}

struct PathService::Impl {
  explicit Impl(PathServiceOptions o)
      : options(std::move(o)),
        cells(cache::LruLimits{.max_entries = options.max_cells, .max_bytes = options.max_cell_bytes},
              [](const std::string& hash, const std::shared_ptr<CellEntry>& c) {
                spdlog::info("cell {} evicted from the cache; its roadmap builds stop", hash);
                c->Cancel();
              }) {
    if (options.estimate_cache_bytes > 0) {
      Status fits;
      if (options.memory) {
        fits = options.memory->TryReserve(limits::SatMul(options.estimate_cache_bytes, 2),
                                          "the EstimateMoves cache", &estimate_memory);
      }
      if (fits.ok()) {
        estimates = std::make_unique<EstimateCache>(
            EstimateCacheLimits{.max_bytes = options.estimate_cache_bytes});
      } else {
        spdlog::warn("EstimateMoves cache off: {}", fits.message);
      }
    }
  }

  PathServiceOptions options;
  cache::LruCache<std::string, CellEntry> cells;
  limits::Reservation estimate_memory;
  std::unique_ptr<EstimateCache> estimates;  // null: none (each call links again)

  // The request's scene, built and cached on a miss; null when it names a scene by scene_hash
  // alone that is not cached (answer SCENE_UNKNOWN).
  template <class Request>
  std::shared_ptr<CellEntry> Cell(const Request& request) {
    return CellOf(config::ResolveSceneRef(request), request);
  }
  // A request that always carries its robot and cell (EstimateMovesRequest has no scene_hash).
  template <class Request>
  std::shared_ptr<CellEntry> CarriedCell(const Request& request) {
    return CellOf(config::ResolveSceneRef(request.has_robot(), request.robot(), request.has_cell(),
                                          request.cell(), ""),
                  request);
  }
  template <class Request>
  std::shared_ptr<CellEntry> CellOf(const config::SceneRef& scene, const Request& request) {
    if (auto hit = cells.Get(scene.hash)) return hit;
    if (!scene.carried) return nullptr;
    // Parse outside the lock (meshes can be large); the first insert wins.
    auto c = std::make_shared<CellEntry>();
    if (options.memory) {
      c->memory = options.memory->Reserve(EstimateCellBytes(request.robot(), request.cell()),
                                          "a new cell");
    }
    c->hash = scene.hash;
    // The same constructor as the IK service's (link meshes and URDF links included).
    c->model = collision::CollisionModelFromProto(request.robot(), request.cell());
    c->robot = c->model->robot();
    c->cell = c->model->cell();
    // Task seeds (IK over a grid) are computed by the background builds, not here: the first
    // request for a cell should not wait for them.
    return cells.Insert(scene.hash, std::move(c),
                        EstimatedCellBytes(request.robot(), request.cell(), options.roadmap));
  }

  RoadmapEntry* Roadmap(CellEntry* c, const std::string& holding) {
    const std::string context = ContextName(holding);
    std::lock_guard lock(c->mu);
    auto& slot = c->roadmaps[context];
    if (!slot) {
      auto e = std::make_unique<RoadmapEntry>();
      e->context = context;
      e->space = SpaceFor(*c, holding);
      e->options = options.roadmap;
      if (options.task_seeds) {
        e->seed_robot = &c->robot;
        e->seed_cell = &c->cell;
        e->max_task_seeds = options.max_task_seeds;
      }
      if (!options.cache_dir.empty()) {
        e->cache_file = options.cache_dir + "/roadmap-" + c->hash.substr(0, 32) + "-" +
                        FileSafe(context) + ".bin";
        e->cache_dir = options.cache_dir;
        e->cache_dir_limits = options.cache_dir_limits;
      }
      // An evicted cell still serves the requests that hold it, without a roadmap.
      if (c->evicted) {
        e->stop = true;
      } else {
        Status fits;
        if (options.memory) {
          fits = options.memory->TryReserve(EstimateRoadmapBytes(e->options),
                                            "the roadmap " + context, &e->memory);
        }
        if (fits.ok()) {
          e->builder = std::thread(Build, e.get(), c->hash);
        } else {
          // Not built: its segments are planned directly or by RRTConnect.
          e->note = "not built: " + fits.message;
          e->stop = true;
          spdlog::warn("roadmap {} {}: {}", c->hash.substr(0, 12), context, e->note);
        }
      }
      slot = std::move(e);
    }
    return slot.get();
  }

  void CheckHolding(const CellEntry& c, const std::string& holding, const std::string& field) {
    if (holding.empty()) return;
    for (const auto& w : c.cell.workpiece_types) {
      if (w.name == holding) return;
    }
    ThrowInvalidArgument(field, "unknown workpiece type '" + holding + "' (not in cell.workpiece_types)");
  }

  static v1::SegmentOutcome OutcomeToProto(SegmentOutcome o) {
    switch (o) {
      case SegmentOutcome::kPlanned: return v1::SEGMENT_PLANNED;
      case SegmentOutcome::kNoPathInBudget: return v1::SEGMENT_NO_PATH_IN_BUDGET;
      case SegmentOutcome::kDisconnected: return v1::SEGMENT_DISCONNECTED;
      case SegmentOutcome::kStartOrGoalInvalid: return v1::SEGMENT_START_OR_GOAL_INVALID;
    }
    return v1::SEGMENT_OUTCOME_UNSPECIFIED;
  }

  void ToProto(const SegmentResult& r, uint32_t index, v1::Segment* s) {
    s->set_index(index);
    s->set_planner(r.planner);
    for (const Joints& q : r.waypoints) kinematics::JointsToProto(q, s->add_waypoints());
    for (const TimedPoint& p : r.trajectory.points) {
      v1::TrajectoryPoint* tp = s->add_points();
      tp->set_t(p.t);
      for (int j = 0; j < kDof; ++j) {
        tp->add_q(p.q[j]);
        tp->add_qd(p.qd[j]);
        tp->add_qdd(p.qdd[j]);
      }
    }
    s->set_duration_s(r.trajectory.duration);
    s->set_straight_duration_s(r.straight_duration_s);
    v1::PlanStats* st = s->mutable_stats();
    st->set_plan_ms(r.plan_ms);
    st->set_smooth_ms(r.smooth_ms);
    st->set_validate_ms(r.validate_ms);
    st->set_raw_waypoints(static_cast<uint32_t>(r.raw_path.size()));
    st->set_waypoints(static_cast<uint32_t>(r.waypoints.size()));
    st->set_path_length_rad(r.path_length_rad);
    st->set_tried(r.tried);
    for (const Eigen::Isometry3d& t : r.tcp_path) kinematics::PoseToProto(t, s->add_tcp_path());
    if (!r.tcp_path.empty()) s->set_max_line_deviation_m(r.max_line_deviation);
  }

  SegmentResult PlanSpec(CellEntry* c, const v1::SegmentSpec& spec, const v1::PathOptions& opt,
                         const std::string& field, Clock::time_point deadline,
                         const std::atomic<bool>* cancel) {
    CheckHolding(*c, spec.holding(), field + ".holding");
    SegmentRequest req;
    req.start = kinematics::JointsFromProto(spec.start(), field + ".start");
    req.goal = kinematics::JointsFromProto(spec.goal(), field + ".goal");
    req.seed = opt.seed() + spec.index();
    req.skip_smoothing = opt.skip_smoothing();
    req.bump_candidates = options.bump_candidates;
    req.timing.method = options.timing;
    req.field = field;
    req.cancel = cancel;
    double budget = limits::BudgetMsOrDefault(opt.time_budget_ms(), kDefaultBudgetMs, "options.time_budget_ms");
    if (deadline != Clock::time_point::max()) {
      const double left = std::chrono::duration<double, std::milli>(deadline - Clock::now()).count();
      budget = std::min(budget, left * 0.9);
      if (budget <= 0) {
        throw StatusError(Status{StatusCode::kDeadlineExceeded, "the request's deadline passed", field});
      }
    }
    req.time_budget_ms = budget;
    // The segment's own world (present workpieces, contact zone) is checked per query.
    const QueryWorld world(*c->model, spec, req.start, req.goal, field);
    if (spec.kind() != v1::SEGMENT_KIND_TRANSFER) {
      // A pick's straight-line tool move: no roadmap, no search.
      LinearRequest lin;
      lin.start = req.start;
      lin.goal = req.goal;
      lin.field = field;
      const double v = spec.linear_speed();
      if (!std::isfinite(v) || v < 0 || v > kMaxLinearSpeed)
        ThrowInvalidArgument(field + ".linear_speed", "must be a TCP speed in m/s, 0..2 (0 = default 0.25)");
      lin.speed = v > 0 ? v : kDefaultLinearSpeed;
      // A line has no roadmap: its dense check is the whole world's (pieces, contact zone).
      const PlanningSpace base = SpaceFor(*c, spec.holding());
      return PlanLinearSegment(c->robot, world.Trivial() ? base : world.Space(base), lin);
    }
    RoadmapEntry* e = Roadmap(c, spec.holding());
    SegmentResult r;
    if (world.Trivial()) {
      r = PlanOneSegment(e->space, e->ready.load(), req);
    } else {
      const PlanningSpace full = world.Space(e->space), pieces = world.PiecesSpace(e->space);
      const QuerySpaces spaces{&e->space, {&full, &pieces}};
      r = PlanOneSegment(full, e->ready.load(), req, &spaces);
    }
    spdlog::debug("segment {} {}: plan {:.1f} ms, smooth {:.1f} ms, validate {:.1f} ms, {} -> {} waypoints; {}",
                  spec.index(), r.planner, r.plan_ms, r.smooth_ms, r.validate_ms, r.raw_path.size(),
                  r.waypoints.size(), r.tried);
    return r;
  }
};

PathService::PathService(PathServiceOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}

PathService::~PathService() = default;

v1::PlanSegmentResponse PathService::PlanSegment(const v1::PlanSegmentRequest& request,
                                                 Clock::time_point deadline,
                                                 const std::atomic<bool>* cancel) {
  limits::BudgetMsOrDefault(request.options().time_budget_ms(), kDefaultBudgetMs, "options.time_budget_ms");
  v1::PlanSegmentResponse resp;
  const std::shared_ptr<CellEntry> c = impl_->Cell(request);
  if (!c) {
    resp.set_scene(v1::SCENE_UNKNOWN);
    return resp;
  }
  const SegmentResult r =
      impl_->PlanSpec(c.get(), request.segment(), request.options(), "segment", deadline, cancel);
  resp.set_outcome(Impl::OutcomeToProto(r.outcome));
  if (r.outcome == SegmentOutcome::kPlanned) {
    impl_->ToProto(r, request.segment().index(), resp.mutable_segment());
  } else {
    resp.set_detail(r.detail);
    resp.set_field(r.field);
  }
  return resp;
}

void PathService::PlanSegments(const v1::PlanSegmentsRequest& request,
                               const std::function<void(const v1::PlanSegmentsItem&)>& emit,
                               Clock::time_point deadline, const std::atomic<bool>* cancel) {
  // Request-wide checks first: they fail the call, not one item per segment.
  limits::BudgetMsOrDefault(request.options().time_budget_ms(), kDefaultBudgetMs, "options.time_budget_ms");
  if (request.segments_size() > kMaxPlanSegments) {
    throw StatusError(Status{StatusCode::kResourceExhausted,
                             std::to_string(request.segments_size()) + " segments; at most " +
                                 std::to_string(kMaxPlanSegments) + " per call",
                             "segments"});
  }
  const std::shared_ptr<CellEntry> c = impl_->Cell(request);
  if (!c) {
    v1::PlanSegmentsItem item;
    item.set_scene(v1::SCENE_UNKNOWN);
    emit(item);
    return;
  }
  const int n = request.segments_size();
  std::mutex emit_mu;
  const auto plan_one = [&](int i) {
    const v1::SegmentSpec& spec = request.segments(i);
    v1::PlanSegmentsItem item;
    item.set_index(spec.index());
    try {
      const SegmentResult r = impl_->PlanSpec(c.get(), spec, request.options(),
                                              "segments[" + std::to_string(i) + "]", deadline,
                                              cancel);
      item.set_outcome(Impl::OutcomeToProto(r.outcome));
      item.set_ok(r.outcome == SegmentOutcome::kPlanned);
      if (item.ok()) {
        impl_->ToProto(r, spec.index(), item.mutable_segment());
      } else {
        item.set_error_message(r.detail);
      }
    } catch (const StatusError& e) {
      item.set_ok(false);
      item.set_error_code(static_cast<uint32_t>(e.status().code));
      item.set_error_message(e.status().ToString());
    } catch (const std::exception& e) {
      item.set_ok(false);
      item.set_error_code(static_cast<uint32_t>(StatusCode::kInternal));
      item.set_error_message(e.what());
    }
    std::lock_guard lock(emit_mu);
    emit(item);
  };
  concurrency::ParallelFor(n, impl_->options.segment_workers, plan_one);
}

v1::LocateConfigsResponse PathService::LocateConfigs(const v1::LocateConfigsRequest& request,
                                                     Clock::time_point deadline) {
  v1::LocateConfigsResponse resp;
  const std::shared_ptr<CellEntry> c = impl_->Cell(request);
  if (!c) {
    resp.set_scene(v1::SCENE_UNKNOWN);
    return resp;
  }
  impl_->CheckHolding(*c, request.holding(), "holding");
  if (request.configs_size() > kMaxLocateConfigs) {
    throw StatusError(Status{StatusCode::kResourceExhausted,
                             std::to_string(request.configs_size()) + " configurations; at most " +
                                 std::to_string(kMaxLocateConfigs) + " per call",
                             "configs"});
  }
  std::vector<Joints> qs;
  qs.reserve(request.configs_size());
  for (int i = 0; i < request.configs_size(); ++i) {
    qs.push_back(kinematics::JointsFromProto(request.configs(i), "configs[" + std::to_string(i) + "]"));
  }
  RoadmapEntry* e = impl_->Roadmap(c.get(), request.holding());
  const Roadmap* rm = e->ready.load();
  const bool complete = rm && rm->Complete();
  resp.set_roadmap_complete(complete);
  {
    std::lock_guard lock(e->mu);
    resp.set_roadmap_fingerprint(e->fingerprint);
  }
  if (rm) {
    resp.set_roadmap_nodes(static_cast<uint32_t>(rm->nodes().size()));
    resp.set_roadmap_components(rm->ComponentCount());
  }
  // Grasps and put-downs holding a piece rest on their supports (issue #15).
  const PlanningSpace advice = RestPoseAdviceSpace(*c->model, e->space, request.holding());
  for (const Joints& q : qs) {
    if (Clock::now() >= deadline) {
      throw StatusError(Status{StatusCode::kDeadlineExceeded,
                               "the request's deadline passed after " +
                                   std::to_string(resp.locations_size()) + " of " +
                                   std::to_string(qs.size()) + " configurations",
                               "configs"});
    }
    v1::ConfigLocation* out = resp.add_locations();
    if (!complete) continue;  // LOCATION_UNKNOWN
    if (!e->space.WithinLimits(q)) {
      out->set_status(v1::LOCATION_INVALID);
      out->set_reason("outside the joint limits");
      continue;
    }
    const StateCheck sc = advice.check(q);
    if (!sc.valid) {
      out->set_status(v1::LOCATION_INVALID);
      out->set_reason("in collision: " + sc.body_a + " touches " + sc.body_b);
      continue;
    }
    const RoadmapLocation loc = rm->Locate(advice, q);
    if (loc.status == LocateStatus::kLocated) {
      out->set_status(v1::LOCATION_LOCATED);
      out->set_component(loc.component);
      out->set_component_size(loc.component_size);
    } else {
      out->set_status(v1::LOCATION_NOT_REACHABLE);
    }
  }
  return resp;
}

v1::EstimateMovesResponse PathService::EstimateMoves(const v1::EstimateMovesRequest& request,
                                                     Clock::time_point deadline) {
  const std::shared_ptr<CellEntry> c = impl_->CarriedCell(request);
  impl_->CheckHolding(*c, request.holding(), "holding");
  if (request.configs_size() > kMaxEstimateConfigs) {
    ThrowInvalidArgument("configs", std::to_string(request.configs_size()) +
                                        " configurations; at most " +
                                        std::to_string(kMaxEstimateConfigs) + " per call");
  }
  if (request.moves_size() > kMaxEstimateMoves) {
    ThrowInvalidArgument("moves", std::to_string(request.moves_size()) + " moves; at most " +
                                      std::to_string(kMaxEstimateMoves) + " per call");
  }
  RoadmapEntry* e = impl_->Roadmap(c.get(), request.holding());
  std::vector<Joints> qs;
  qs.reserve(request.configs_size());
  for (int i = 0; i < request.configs_size(); ++i) {
    const std::string field = "configs[" + std::to_string(i) + "]";
    qs.push_back(kinematics::JointsFromProto(request.configs(i), field));
    if (!e->space.WithinLimits(qs.back())) ThrowInvalidArgument(field, "outside the joint limits");
  }
  for (int m = 0; m < request.moves_size(); ++m) {
    const auto& mv = request.moves(m);
    for (const uint32_t idx : {mv.from(), mv.to()}) {
      if (idx >= qs.size()) {
        ThrowInvalidArgument("moves[" + std::to_string(m) + "]",
                             "configuration index " + std::to_string(idx) + " out of range (" +
                                 std::to_string(qs.size()) + " configs)");
      }
    }
  }
  const Roadmap* rm = e->ready.load();
  v1::EstimateMovesResponse resp;
  const bool complete = rm && rm->Complete();
  resp.set_roadmap_complete(complete);
  if (!complete) {
    for (int m = 0; m < request.moves_size(); ++m) resp.add_estimates();  // ESTIMATE_UNKNOWN
    return resp;
  }
  const PlanningSpace advice = RestPoseAdviceSpace(*c->model, e->space, request.holding());
  EstimateCache* shared = impl_->estimates.get();
  std::string scope;
  if (shared) {
    std::lock_guard lock(e->mu);
    scope = EstimateCache::Scope(c->hash, e->context, e->fingerprint);
  }
  for (size_t i = 0; i < qs.size(); ++i) {
    // A configuration linked before in this scope was checked free then.
    if (shared && shared->Linked(EstimateCache::Key(scope, qs[i]))) continue;
    const StateCheck sc = advice.check(qs[i]);
    if (!sc.valid) {
      ThrowInvalidArgument("configs[" + std::to_string(i) + "]",
                           "in collision: " + sc.body_a + " touches " + sc.body_b);
    }
  }
  MoveEstimatorOptions eo;
  if (impl_->options.bump_candidates > 0) eo.bump_scale = kBumpEstimateScale;  // as planned
  MoveEstimator est(advice, *rm, std::move(qs), eo, shared, std::move(scope));
  for (int m = 0; m < request.moves_size(); ++m) {
    if (Clock::now() >= deadline) {
      throw StatusError(Status{StatusCode::kDeadlineExceeded,
                               "the request's deadline passed after " + std::to_string(m) + " of " +
                                   std::to_string(request.moves_size()) + " moves",
                               "moves"});
    }
    const MoveEstimate me = est.Estimate(request.moves(m).from(), request.moves(m).to());
    v1::MoveTimeEstimate* out = resp.add_estimates();
    out->set_source(me.source == EstimateSource::kStraight  ? v1::ESTIMATE_STRAIGHT
                    : me.source == EstimateSource::kRoadmap ? v1::ESTIMATE_ROADMAP
                                                            : v1::ESTIMATE_NO_PATH);
    out->set_time_s(me.time_s);
  }
  return resp;
}

v1::RoadmapStatusResponse PathService::RoadmapStatus(const v1::RoadmapStatusRequest& request) {
  v1::RoadmapStatusResponse resp;
  const std::shared_ptr<CellEntry> c = impl_->Cell(request);
  if (!c) {
    resp.set_scene(v1::SCENE_UNKNOWN);
    return resp;
  }
  std::vector<std::string> holdings{""};
  for (const auto& w : c->cell.workpiece_types) holdings.push_back(w.name);
  resp.set_cell_hash(c->hash);
  for (const std::string& h : holdings) {
    RoadmapEntry* e = impl_->Roadmap(c.get(), h);
    v1::RoadmapInfo* info = resp.add_roadmaps();
    info->set_context(e->context);
    info->set_cache_file(e->cache_file);
    std::lock_guard lock(e->mu);
    info->set_built(e->built);
    info->set_loaded_from_cache(e->loaded_from_cache);
    info->set_build_ms(e->build_ms);
    if (const Roadmap* rm = e->ready.load()) {
      const RoadmapStats st = rm->Stats();
      info->set_nodes(st.nodes);
      info->set_edges(st.edges);
      info->set_components(st.components);
      info->set_largest_component(st.largest_component);
    }
  }
  return resp;
}

bool PathService::WaitUntilBuilt(const v1::RobotModel& robot, const v1::CellModel& cell,
                                 const std::string& context, std::chrono::milliseconds timeout) {
  v1::RoadmapStatusRequest request;
  *request.mutable_robot() = robot;
  *request.mutable_cell() = cell;
  const std::shared_ptr<CellEntry> c = impl_->Cell(request);
  RoadmapEntry* e = impl_->Roadmap(c.get(), HoldingOf(context));
  std::unique_lock lock(e->mu);
  return e->cv.wait_for(lock, timeout, [&] { return e->built || e->stop.load(); }) && e->built;
}

cache::LruStats PathService::estimate_links_stats() const {
  return impl_->estimates ? impl_->estimates->links_stats() : cache::LruStats{};
}

cache::LruStats PathService::estimate_times_stats() const {
  return impl_->estimates ? impl_->estimates->times_stats() : cache::LruStats{};
}

CellCacheStats PathService::cell_cache() const {
  const cache::LruStats s = impl_->cells.stats();
  return CellCacheStats{s.entries, s.bytes, s.evictions};
}

}  // namespace cellplan::path
