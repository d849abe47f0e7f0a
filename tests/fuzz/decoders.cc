#include "tests/fuzz/decoders.h"

#include <algorithm>
#include <chrono>

#include "cellplan/v1/gateway.pb.h"
#include "cellplan/v1/ik.pb.h"
#include "cellplan/v1/path.pb.h"
#include "cellplan/v1/sequencing.pb.h"
#include "common/collision/cell_model.h"
#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/kinematics/robot_proto.h"
#include "common/limits/memory_budget.h"
#include "common/rpc/envelope.h"
#include "common/status/status.h"
#include "gateway/client/task_file.h"
#include "gateway/plan_orchestrator.h"
#include "services/ik/lib/solve_workpieces.h"
#include "services/sequencing/lib/sequencing_service.h"

namespace cellplan::fuzz {
namespace {

std::string AsString(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

template <class F>
void Guard(F&& f) {
  try {
    f();
  } catch (const StatusError&) {
    // A clear error is the right answer to bad input.
  }
}

void DecodeRpcEnvelope(const uint8_t* data, size_t size) {
  // Frames separated by 0xff 0x00, as many as the input has.
  std::vector<std::string> frames(1);
  for (size_t i = 0; i < size; ++i) {
    if (i + 1 < size && data[i] == 0xff && data[i + 1] == 0x00) {
      frames.emplace_back();
      ++i;
    } else {
      frames.back().push_back(static_cast<char>(data[i]));
    }
  }
  v1::RequestEnvelope env;
  (void)rpc::DecodeRequestFrames(frames, 1u << 16, &env);
}

void DecodeIkRequest(const uint8_t* data, size_t size) {
  v1::SolveWorkpiecesRequest req;
  if (!req.ParseFromArray(data, static_cast<int>(size))) return;
  // The service's own bounds, no harness clamps: the caps (workpieces, poses, symmetry, pose
  // steps), a deadline, a reply limit and a memory budget, as cellplan-ik runs them.
  static ik::WorkpieceSolver solver;
  static limits::MemoryBudget memory(64u << 20, "fuzz");
  ik::SolveLimits lim;
  lim.deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
  lim.max_reply_bytes = 4u << 20;
  lim.memory = &memory;
  v1::SolveWorkpiecesResponse resp;
  Guard([&] { solver.SolveInto(req, &resp, lim); });
}

void DecodeSequenceRequest(const uint8_t* data, size_t size) {
  v1::SequenceRequest req;
  if (!req.ParseFromArray(data, static_cast<int>(size))) return;
  // The service's own bounds: caps, the budget rule, a deadline and a memory budget.
  static limits::MemoryBudget memory(64u << 20, "fuzz");
  v1::SequenceResponse resp;
  (void)sequencing::HandleSequence(req, &resp, std::chrono::steady_clock::now() + std::chrono::milliseconds(100),
                                   &memory);
}

void DecodePathRequest(const uint8_t* data, size_t size) {
  // What the path service decodes before planning: robot, cell, both ends, the held type.
  v1::PlanSegmentRequest req;
  if (!req.ParseFromArray(data, static_cast<int>(size))) return;
  Guard([&] {
    const auto model = collision::CollisionModelFromProto(req.robot(), req.cell());
    const auto start = kinematics::JointsFromProto(req.segment().start(), "segment.start");
    const auto goal = kinematics::JointsFromProto(req.segment().goal(), "segment.goal");
    (void)model->Check(start, req.segment().holding());
    (void)model->Check(goal, req.segment().holding());
  });
}

// Backends that are never there: RunPlan must validate the request and end with a clear status.
class AbsentBackends : public gateway::Backends {
 public:
  Status SolveWorkpieces(const v1::SolveWorkpiecesRequest&, v1::SolveWorkpiecesResponse*,
                         gateway::Clock::time_point) override {
    return {StatusCode::kUnavailable, "fuzz: no IK service", ""};
  }
  Status Sequence(const v1::SequenceRequest&, v1::SequenceResponse*,
                  gateway::Clock::time_point) override {
    return {StatusCode::kUnavailable, "fuzz: no sequencing service", ""};
  }
  Status PlanSegment(const v1::PlanSegmentRequest&, v1::PlanSegmentResponse*,
                     gateway::Clock::time_point) override {
    return {StatusCode::kUnavailable, "fuzz: no path service", ""};
  }
  Status LocateConfigs(const v1::LocateConfigsRequest&, v1::LocateConfigsResponse*,
                       gateway::Clock::time_point) override {
    return {StatusCode::kUnavailable, "fuzz: no path service", ""};
  }
};

void DecodePlanRequest(const uint8_t* data, size_t size) {
  v1::PlanRequest req;
  if (!req.ParseFromArray(data, static_cast<int>(size))) return;
  AbsentBackends backends;
  Guard([&] {
    (void)gateway::RunPlan(req, gateway::Clock::now() + std::chrono::seconds(1), backends,
                           [](const v1::PlanEvent&) {});
  });
}

void DecodeTaskFile(const uint8_t* data, size_t size) {
  const std::string text = AsString(data, size);
  client::TaskContext context;
  context.robot.set_preset("ur5");
  context.default_type = "box";
  Guard([&] { (void)client::ParseTaskYaml(text, "fuzz.yaml", context); });
  Guard([&] { (void)client::ParseTaskText(text, "fuzz.txt", context); });
}

void DecodeCellFile(const uint8_t* data, size_t size) {
  // Mesh paths resolve under a folder that does not exist, so no file is read.
  Guard([&] { (void)config::ParseCellYaml(AsString(data, size), "/nonexistent-fuzz-dir", "fuzz.yaml"); });
}

}  // namespace

const std::vector<Target>& Targets() {
  static const std::vector<Target> targets{
      {"rpc_envelope", DecodeRpcEnvelope},     {"ik_request", DecodeIkRequest},
      {"sequence_request", DecodeSequenceRequest}, {"path_request", DecodePathRequest},
      {"plan_request", DecodePlanRequest},     {"task_file", DecodeTaskFile},
      {"cell_file", DecodeCellFile}};
  return targets;
}

Decoder FindDecoder(const std::string& name) {
  for (const auto& t : Targets())
    if (name == t.name) return t.decode;
  return nullptr;
}

}  // namespace cellplan::fuzz
