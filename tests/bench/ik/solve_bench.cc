// Collision check of one configuration (primitive UR5 vs the demo cell) and SolveWorkpieces for 40
// demo workpieces, in-process and as a round trip through cellplan-ik's RPC server over a socket.
// Targets (issue 3): collision check <= 10 us; 40-workpiece round trip <= 20 ms. The SolveWorkpieces
// benchmarks report wall time and the CPU time of the whole process (client and server threads).
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <random>
#include <vector>

#include "cellplan/v1/ik.pb.h"
#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "common/rpc/client.h"
#include "common/rpc/server.h"
#include "services/ik/lib/solve_workpieces.h"
#include "tests/unit/ik/demo_workpieces.h"

namespace cellplan::ik {
namespace {

// The allocator setting of cellplan-ik's main() (services/ik/main.cc); here it also helps the
// client half of the round trip, which a real client may not have.
const int kMallocTuned = [] {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  return 0;
}();

const config::CellFile& DemoCell() {
  static const config::CellFile cell =
      config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml");
  return cell;
}

v1::SolveWorkpiecesRequest DemoRequest(int n) {
  v1::SolveWorkpiecesRequest req;
  *req.mutable_robot() = DemoCell().robot;
  *req.mutable_cell() = DemoCell().cell;
  for (int i = 0; i < n; ++i) *req.add_workpieces() = testing::DemoWorkpiece(i);
  return req;
}

// Configurations the IK service really checks: the solutions of the demo grasp and put-down poses.
std::vector<kinematics::Joints> DemoConfigs(const kinematics::RobotModel& robot) {
  std::vector<kinematics::Joints> out;
  for (int i = 0; i < 40; ++i) {
    const v1::WorkpieceRequest wp = testing::DemoWorkpiece(i);
    for (const auto* p : {&wp.grasp_poses(0), &wp.putaway_poses(0)}) {
      const auto r = kinematics::SolveIk(robot, kinematics::PoseFromProto(*p, "p"));
      int last = -1;
      for (const auto& s : r.solutions) {
        if (s.branch != last) out.push_back(s.q);
        last = s.branch;
      }
    }
  }
  return out;
}

void BM_CollisionCheck_DemoCell(benchmark::State& state) {
  const kinematics::RobotModel robot = kinematics::RobotFromProto(DemoCell().robot);
  const auto cm_ptr = collision::CollisionModelFromProto(DemoCell().robot, DemoCell().cell);
  const collision::CollisionModel& cm = *cm_ptr;
  const auto configs = DemoConfigs(robot);
  const std::string holding = state.range(0) ? "box" : "";
  size_t i = 0, hits = 0;
  for (auto _ : state) {
    hits += cm.Check(configs[i++ % configs.size()], holding).in_collision;
  }
  state.counters["colliding"] = static_cast<double>(hits) / state.iterations();
  state.SetLabel(state.range(0) ? "holding box" : "empty-handed");
}
BENCHMARK(BM_CollisionCheck_DemoCell)->Arg(0)->Arg(1);

void BM_SolveWorkpieces40_InProcess(benchmark::State& state) {
  WorkpieceSolver solver(SolverOptions{.cache_capacity = 4, .threads = static_cast<int>(state.range(0))});
  const v1::SolveWorkpiecesRequest req = DemoRequest(40);
  solver.Solve(req);  // the cell model is built once and cached
  size_t candidates = 0;
  for (auto _ : state) {
    const v1::SolveWorkpiecesResponse r = solver.Solve(req);
    candidates = 0;
    for (const auto& w : r.workpieces()) candidates += w.grasp_size() + w.putaway_size();
    benchmark::DoNotOptimize(r);
  }
  state.counters["candidates"] = static_cast<double>(candidates);
  state.SetLabel("threads=" + std::to_string(state.range(0)));
}
BENCHMARK(BM_SolveWorkpieces40_InProcess)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// Issue #15: the same 40 demo workpieces with the tray sent (every piece at its grasp pose): the
// grasps are also checked against the other 39 pieces. Arg 0: without, 1: with. Counters: the
// candidates, those blocked by a neighbour, and the pieces with no unblocked grasp.
void BM_SolveWorkpieces40_Tray(benchmark::State& state) {
  WorkpieceSolver solver(SolverOptions{.cache_capacity = 4, .threads = 1});
  v1::SolveWorkpiecesRequest req = DemoRequest(40);
  if (state.range(0)) {
    for (const auto& w : req.workpieces()) {
      auto* p = req.add_tray();
      p->set_id(w.id());
      p->set_type(w.type());
      *p->mutable_pose() = w.grasp_poses(0);
    }
  }
  solver.Solve(req);
  size_t candidates = 0, blocked = 0, all_blocked = 0;
  for (auto _ : state) {
    const v1::SolveWorkpiecesResponse r = solver.Solve(req);
    candidates = blocked = all_blocked = 0;
    for (const auto& w : r.workpieces()) {
      size_t b = 0;
      for (const auto& g : w.grasp()) b += g.blocked_by_size() > 0;
      candidates += w.grasp_size();
      blocked += b;
      all_blocked += w.grasp_size() > 0 && b == static_cast<size_t>(w.grasp_size());
    }
    benchmark::DoNotOptimize(r);
  }
  state.counters["grasps"] = static_cast<double>(candidates);
  state.counters["blocked"] = static_cast<double>(blocked);
  state.counters["pieces_all_blocked"] = static_cast<double>(all_blocked);
  state.SetLabel(state.range(0) ? "tray sent" : "no tray");
}
BENCHMARK(BM_SolveWorkpieces40_Tray)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// What the wire adds on top of the solve: serialising and parsing the 40-workpiece answer.
void BM_SolveWorkpieces40_SerializeParse(benchmark::State& state) {
  WorkpieceSolver solver;
  const v1::SolveWorkpiecesResponse resp = solver.Solve(DemoRequest(40));
  std::string bytes;
  for (auto _ : state) {
    bytes.clear();
    resp.SerializeToString(&bytes);
    v1::SolveWorkpiecesResponse back;
    back.ParseFromString(bytes);
    benchmark::DoNotOptimize(back);
  }
  state.counters["reply_MB"] = bytes.size() / 1e6;
}
BENCHMARK(BM_SolveWorkpieces40_SerializeParse)->Unit(benchmark::kMillisecond);

void BM_SolveWorkpieces40_RoundTrip(benchmark::State& state) {
  WorkpieceSolver solver(SolverOptions{.cache_capacity = 4, .threads = static_cast<int>(state.range(0))});
  rpc::ServerOptions so;
  so.service_name = "cellplan.v1.IkService";
  so.endpoint = "tcp://127.0.0.1:0";
  so.workers = 1;
  rpc::Server server(so);
  server.AddUnary<v1::SolveWorkpiecesRequest, v1::SolveWorkpiecesResponse>(
      "cellplan.v1.IkService/SolveWorkpieces",
      [&solver](rpc::CallContext& ctx, const v1::SolveWorkpiecesRequest& req,
                v1::SolveWorkpiecesResponse* resp) {
        solver.SolveInto(req, resp, ctx.deadline());
        return Status::Ok();
      });
  server.Start();
  rpc::ClientOptions co;
  co.endpoints = {server.bound_endpoint()};
  rpc::Client client(co);
  const v1::SolveWorkpiecesRequest req = DemoRequest(40);
  v1::SolveWorkpiecesResponse resp;
  if (!client.Call("cellplan.v1.IkService/SolveWorkpieces", req, &resp).ok()) {
    state.SkipWithError("warm-up call failed");
    return;
  }
  for (auto _ : state) {
    const Status s = client.Call("cellplan.v1.IkService/SolveWorkpieces", req, &resp);
    if (!s.ok()) {
      state.SkipWithError(s.ToString().c_str());
      break;
    }
  }
  state.counters["reply_MB"] = resp.ByteSizeLong() / 1e6;
  state.SetLabel("threads=" + std::to_string(state.range(0)));
  server.Shutdown();
}
BENCHMARK(BM_SolveWorkpieces40_RoundTrip)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
}  // namespace cellplan::ik
