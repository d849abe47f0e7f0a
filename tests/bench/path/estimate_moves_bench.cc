// EstimateMoves on the demo cell as the gateway's improvement rounds call it: batches of 256
// moves (kEstimateChunk) over the same task-like configurations (40 tray grasps, 40 fixture
// put-downs by IK, fixed seed), empty-handed put-down -> grasp and carrying grasp -> put-down.
// A/B in one process: the path service without the cache between calls (every call checks and
// links its configurations again, one Dijkstra per source) and with it (PathServiceOptions::
// estimate_cache_bytes). The moves cycle through all 3200 pairs, so after the first pass the
// cached service pays only each pair's coarse straight check (the gateway never asks a move twice,
// but asks new moves over the same configurations). us_per_pair is CPU time per move.
//   estimate_moves_bench [--benchmark_...]; roadmaps from $CELLPLAN_BENCH_CACHE_DIR, default
//   /tmp/cellplan_path_bench_cache (path_bench's; built on first use).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "common/collision/collision_model.h"
#include "common/kinematics/robot_proto.h"
#include "common/status/status.h"
#include "services/path/lib/path_service.h"
#include "tests/unit/path/demo_util.h"

namespace {

using namespace cellplan;
using namespace cellplan::path;

constexpr int kChunk = 256;

struct Fixture {
  config::CellFile file;
  std::vector<Joints> grasps, puts;
  std::unique_ptr<PathService> cached, uncached;
  // Requests of kChunk moves each, over the configurations they use (as the gateway sends them).
  std::vector<v1::EstimateMovesRequest> chunks;
};

PathService* Service(Fixture& f, size_t cache_bytes) {
  PathServiceOptions o;
  const char* dir = std::getenv("CELLPLAN_BENCH_CACHE_DIR");
  o.cache_dir = dir && *dir ? dir : "/tmp/cellplan_path_bench_cache";
  o.estimate_cache_bytes = cache_bytes;
  auto svc = std::make_unique<PathService>(o);
  for (const char* ctx : {"empty", "holding:box"}) {
    if (!svc->WaitUntilBuilt(f.file.robot, f.file.cell, ctx, std::chrono::minutes(10))) {
      std::fprintf(stderr, "roadmap %s not built\n", ctx);
      std::exit(1);
    }
  }
  auto& slot = cache_bytes ? f.cached : f.uncached;
  slot = std::move(svc);
  return slot.get();
}

// Whether `q` is a valid EstimateMoves configuration in `holding`'s context.
bool Accepted(PathService& svc, const config::CellFile& file, const Joints& q,
              const std::string& holding) {
  v1::EstimateMovesRequest r;
  *r.mutable_robot() = file.robot;
  *r.mutable_cell() = file.cell;
  r.set_holding(holding);
  kinematics::JointsToProto(q, r.add_configs());
  try {
    svc.EstimateMoves(r);
    return true;
  } catch (const StatusError&) {
    return false;
  }
}

Fixture& Get() {
  static Fixture* f = [] {
    spdlog::set_level(spdlog::level::warn);
    auto* fx = new Fixture;
    fx->file = testing::LoadDemoCell();
    const kinematics::RobotModel robot = kinematics::RobotFromProto(fx->file.robot);
    const auto model = collision::CollisionModelFromProto(fx->file.robot, fx->file.cell);
    PathService* probe = Service(*fx, 0);
    std::mt19937_64 rng(20261220);
    std::uniform_real_distribution<double> unit(0, 1);
    // Put-downs: the 5 x 8 fixture grid; grasps: the tray area (path_bench's task-like pairs).
    for (int px = 0; px < 5; ++px) {
      for (int py = 0; py < 8; ++py) {
        auto p = testing::TopDownConfig(robot, *model, 0.30 + 0.05 * px, 0.175 + 0.05 * py, 0.06, 0,
                                        "box", testing::Home());
        if (p && model->IsFree(*p, "") && Accepted(*probe, fx->file, *p, "") &&
            Accepted(*probe, fx->file, *p, "box")) {
          fx->puts.push_back(*p);
        }
      }
    }
    for (int tries = 0; fx->grasps.size() < 40 && tries < 2000; ++tries) {
      const double gx = 0.25 + 0.3 * unit(rng), gy = -0.40 + 0.2 * unit(rng), yaw = M_PI * unit(rng);
      auto g = testing::TopDownConfig(robot, *model, gx, gy, 0.04, yaw, "box", testing::Home());
      if (g && model->IsFree(*g, "") && Accepted(*probe, fx->file, *g, "") &&
          Accepted(*probe, fx->file, *g, "box")) {
        fx->grasps.push_back(*g);
      }
    }
    // Moves: put-down -> grasp (empty-handed), then grasp -> put-down (carrying), in chunks.
    for (const std::string holding : {"", "box"}) {
      const auto& from = holding.empty() ? fx->puts : fx->grasps;
      const auto& to = holding.empty() ? fx->grasps : fx->puts;
      v1::EstimateMovesRequest* r = nullptr;
      std::vector<int> from_idx, to_idx;
      for (size_t i = 0; i < from.size(); ++i) {
        for (size_t j = 0; j < to.size(); ++j) {
          if (!r || r->moves_size() == kChunk) {
            r = &fx->chunks.emplace_back();
            *r->mutable_robot() = fx->file.robot;
            *r->mutable_cell() = fx->file.cell;
            r->set_holding(holding);
            from_idx.assign(from.size(), -1);
            to_idx.assign(to.size(), -1);
          }
          auto index = [&](std::vector<int>& idx, size_t k, const Joints& q) {
            if (idx[k] < 0) {
              idx[k] = r->configs_size();
              kinematics::JointsToProto(q, r->add_configs());
            }
            return static_cast<uint32_t>(idx[k]);
          };
          v1::MoveIndexPair* m = r->add_moves();
          m->set_from(index(from_idx, i, from[i]));
          m->set_to(index(to_idx, j, to[j]));
        }
      }
    }
    std::fprintf(stderr, "[estimate_moves_bench] %zu grasps, %zu put-downs, %zu chunks\n",
                 fx->grasps.size(), fx->puts.size(), fx->chunks.size());
    return fx;
  }();
  return *f;
}

void BM_EstimateMovesBatch(benchmark::State& state) {
  Fixture& f = Get();
  const bool cache = state.range(0) != 0;
  PathService* svc = cache ? (f.cached ? f.cached.get() : Service(f, size_t{32} << 20))
                           : f.uncached.get();
  size_t next = 0, moves = 0, roadmap = 0;
  for (auto _ : state) {
    const v1::EstimateMovesRequest& r = f.chunks[next++ % f.chunks.size()];
    const v1::EstimateMovesResponse resp = svc->EstimateMoves(r);
    moves += resp.estimates_size();
    for (const auto& e : resp.estimates()) roadmap += e.source() == v1::ESTIMATE_ROADMAP;
    benchmark::DoNotOptimize(resp);
  }
  state.SetLabel(cache ? "cache between calls" : "no cache between calls (relinks each call)");
  state.counters["us_per_pair"] =
      benchmark::Counter(static_cast<double>(moves) * 1e-6, benchmark::Counter::kIsRate |
                                                                benchmark::Counter::kInvert);
  state.counters["roadmap_share"] = moves ? static_cast<double>(roadmap) / moves : 0;
  if (cache) {
    state.counters["links_hit_rate"] =
        static_cast<double>(svc->estimate_links_stats().hits) /
        std::max<size_t>(1, svc->estimate_links_stats().hits + svc->estimate_links_stats().misses);
  }
}
// Alternating A/B (no cache, cache, no cache, cache), each long enough to cycle the 13 chunks.
BENCHMARK(BM_EstimateMovesBatch)->Arg(0)->Arg(1)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);

}  // namespace

BENCHMARK_MAIN();
