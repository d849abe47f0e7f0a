#include "services/ik/lib/solve_workpieces.h"

#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "common/concurrency/task_pool.h"
#include "common/config/scene.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "common/status/status.h"

namespace cellplan::ik {
namespace {

using cellplan::v1::IkCandidate;
using cellplan::v1::IkRejection;
using cellplan::v1::RejectReason;
using google::protobuf::RepeatedPtrField;

// More steps than this is not a symmetry but a typo; it would also multiply the work.
constexpr uint32_t kMaxSymmetry = 360;

struct WorkpieceInput {
  std::vector<Eigen::Isometry3d> grasp;
  std::vector<Eigen::Isometry3d> putaway;
  int symmetry = 1;
  std::string holding;  // type name held while putting down; empty: nothing
};

RejectReason ToProto(kinematics::IkRejectReason r) {
  switch (r) {
    case kinematics::IkRejectReason::kOutOfReach: return cellplan::v1::OUT_OF_REACH;
    case kinematics::IkRejectReason::kFkMiss: return cellplan::v1::FK_MISS;
    case kinematics::IkRejectReason::kJointLimit: return cellplan::v1::JOINT_LIMIT;
  }
  return cellplan::v1::REJECT_UNSPECIFIED;
}

void SolveCandidates(const CellContext& ctx, const std::vector<Eigen::Isometry3d>& poses,
                     int symmetry, const std::string& holding, const kinematics::IkOptions& opt,
                     RepeatedPtrField<IkCandidate>* out, RepeatedPtrField<IkRejection>* rejected) {
  for (size_t p = 0; p < poses.size(); ++p) {
    for (int k = 0; k < symmetry; ++k) {
      const Eigen::Isometry3d pose =
          poses[p] * Eigen::AngleAxisd(2 * M_PI * k / symmetry, Eigen::Vector3d::UnitZ());
      const kinematics::IkResult ik = kinematics::SolveIk(ctx.robot, pose, opt);
      for (const kinematics::IkRejection& r : ik.rejected) {
        IkRejection* rej = rejected->Add();
        rej->set_pose_index(static_cast<uint32_t>(p));
        rej->set_symmetry_step(static_cast<uint32_t>(k));
        rej->set_branch(r.branch);
        rej->set_reason(ToProto(r.reason));
        rej->set_detail(r.detail);
        if (r.reason != kinematics::IkRejectReason::kOutOfReach) {
          kinematics::JointsToProto(r.q, rej->mutable_config());
        }
      }
      // Solutions of one branch are consecutive 2pi variants: one collision check per branch.
      size_t i = 0;
      while (i < ik.solutions.size()) {
        size_t j = i;
        while (j < ik.solutions.size() && ik.solutions[j].branch == ik.solutions[i].branch) ++j;
        const collision::CollisionResult c = ctx.collision->Check(ik.solutions[i].q, holding);
        if (c.in_collision) {
          IkRejection* rej = rejected->Add();
          rej->set_pose_index(static_cast<uint32_t>(p));
          rej->set_symmetry_step(static_cast<uint32_t>(k));
          rej->set_branch(ik.solutions[i].branch);
          rej->set_reason(c.self_collision ? cellplan::v1::SELF_COLLISION
                                           : cellplan::v1::CELL_COLLISION);
          rej->set_detail("collision: " + c.body_a + " with " + c.body_b);
          kinematics::JointsToProto(ik.solutions[i].q, rej->mutable_config());
        } else {
          out->Reserve(out->size() + static_cast<int>(j - i));
          for (size_t s = i; s < j; ++s) {
            IkCandidate* cand = out->Add();
            kinematics::JointsToProto(ik.solutions[s].q, cand->mutable_config());
            cand->set_pose_index(static_cast<uint32_t>(p));
            cand->set_symmetry_step(static_cast<uint32_t>(k));
            cand->set_branch(static_cast<uint32_t>(ik.solutions[s].branch));
          }
        }
        i = j;
      }
    }
  }
}

// "no collision-free grasp: 8 out of reach, 6 cell collision (collision: forearm with post)"
std::string Summarise(const char* what, const RepeatedPtrField<IkRejection>& rejected) {
  std::map<int, int> counts;
  std::map<int, std::string> example;
  for (const IkRejection& r : rejected) {
    counts[r.reason()]++;
    if (!example.count(r.reason())) example[r.reason()] = r.detail();
  }
  std::string s = std::string("no valid ") + what + " configuration";
  if (counts.empty()) return s;
  s += ":";
  bool first = true;
  for (const auto& [reason, n] : counts) {
    std::string name = cellplan::v1::RejectReason_Name(static_cast<RejectReason>(reason));
    for (char& ch : name) ch = (ch == '_') ? ' ' : static_cast<char>(std::tolower(ch));
    s += (first ? " " : ", ") + std::to_string(n) + " " + name;
    if (reason == cellplan::v1::SELF_COLLISION || reason == cellplan::v1::CELL_COLLISION) {
      s += " (e.g. " + example[reason] + ")";
    }
    first = false;
  }
  return s;
}

double ReadTolerance(double v, const std::string& field) {
  if (!std::isfinite(v) || v < 0) {
    ThrowInvalidArgument(field, "must be a finite non-negative number (0 = default 1e-6)");
  }
  return v == 0 ? 1e-6 : v;
}

}  // namespace

WorkpieceSolver::WorkpieceSolver(SolverOptions options)
    : options_(options), cache_(options.cache_capacity, options.cache_max_bytes) {}

cellplan::v1::SolveWorkpiecesResponse WorkpieceSolver::Solve(
    const cellplan::v1::SolveWorkpiecesRequest& request,
    std::chrono::steady_clock::time_point deadline) {
  cellplan::v1::SolveWorkpiecesResponse response;
  SolveInto(request, &response, deadline);
  return response;
}

void WorkpieceSolver::SolveInto(const cellplan::v1::SolveWorkpiecesRequest& request,
                                cellplan::v1::SolveWorkpiecesResponse* out,
                                std::chrono::steady_clock::time_point deadline,
                                const std::atomic<bool>* cancel) {
  const auto t0 = std::chrono::steady_clock::now();
  kinematics::IkOptions opt;
  opt.position_tolerance =
      ReadTolerance(request.options().position_tolerance(), "options.position_tolerance");
  opt.rotation_tolerance =
      ReadTolerance(request.options().rotation_tolerance(), "options.rotation_tolerance");

  const config::SceneRef scene = config::ResolveSceneRef(request);
  const std::shared_ptr<const CellContext> ctx =
      scene.carried ? cache_.Get(request.robot(), request.cell(), scene.hash) : cache_.Find(scene.hash);
  if (!ctx) {
    out->Clear();
    out->set_scene(cellplan::v1::SCENE_UNKNOWN);
    return;
  }

  // Validate the whole batch before solving anything.
  const int n = request.workpieces_size();
  std::vector<WorkpieceInput> inputs(n);
  std::set<std::string> ids;
  for (int w = 0; w < n; ++w) {
    const cellplan::v1::WorkpieceRequest& wp = request.workpieces(w);
    const std::string f = "workpieces[" + std::to_string(w) + "]";
    if (wp.id().empty()) ThrowInvalidArgument(f + ".id", "is empty");
    if (!ids.insert(wp.id()).second) {
      ThrowInvalidArgument(f + ".id", "duplicate workpiece id '" + wp.id() + "'");
    }
    WorkpieceInput& in = inputs[w];
    if (wp.grasp_poses_size() == 0) ThrowInvalidArgument(f + ".grasp_poses", "no grasp pose given");
    if (wp.putaway_poses_size() == 0) {
      ThrowInvalidArgument(f + ".putaway_poses", "no put-down pose given");
    }
    for (int k = 0; k < wp.grasp_poses_size(); ++k) {
      in.grasp.push_back(kinematics::PoseFromProto(
          wp.grasp_poses(k), f + ".grasp_poses[" + std::to_string(k) + "]"));
    }
    for (int k = 0; k < wp.putaway_poses_size(); ++k) {
      in.putaway.push_back(kinematics::PoseFromProto(
          wp.putaway_poses(k), f + ".putaway_poses[" + std::to_string(k) + "]"));
    }
    if (wp.symmetry() > kMaxSymmetry) {
      ThrowInvalidArgument(f + ".symmetry", "is " + std::to_string(wp.symmetry()) +
                                                ", at most " + std::to_string(kMaxSymmetry));
    }
    in.symmetry = wp.symmetry() <= 1 ? 1 : static_cast<int>(wp.symmetry());
    const auto& types = ctx->cell.workpiece_types;
    if (wp.type().empty()) {
      // The cell's first type; a cell without types puts down empty-handed.
      in.holding = types.empty() ? std::string() : types.front().name;
    } else {
      bool known = false;
      for (const auto& t : types) known |= (t.name == wp.type());
      if (!known) {
        std::string names;
        for (const auto& t : types) names += (names.empty() ? "" : ", ") + t.name;
        ThrowInvalidArgument(f + ".type", "unknown workpiece type '" + wp.type() +
                                              "' (the cell has: " + names + ")");
      }
      in.holding = wp.type();
    }
  }

  // Built in a local and swapped in, so that `out` is untouched when this throws.
  cellplan::v1::SolveWorkpiecesResponse response;
  response.set_cell_hash(ctx->hash);
  for (int w = 0; w < n; ++w) response.add_workpieces()->set_id(request.workpieces(w).id());

  const auto solve_one = [&](int w) {
    if (cancel && cancel->load()) {
      throw StatusError(Status{StatusCode::kCancelled, "cancelled by the caller after " +
                                                           std::to_string(w) + " of " +
                                                           std::to_string(n) + " workpieces",
                               ""});
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      throw StatusError(Status{StatusCode::kDeadlineExceeded,
                               "deadline passed after " + std::to_string(w) + " of " +
                                   std::to_string(n) + " workpieces",
                               ""});
    }
    cellplan::v1::WorkpieceSolution* sol = response.mutable_workpieces(w);
    const WorkpieceInput& in = inputs[w];
    SolveCandidates(*ctx, in.grasp, in.symmetry, "", opt, sol->mutable_grasp(),
                    sol->mutable_grasp_rejected());
    SolveCandidates(*ctx, in.putaway, in.symmetry, in.holding, opt, sol->mutable_putaway(),
                    sol->mutable_putaway_rejected());
    const bool has_grasp = sol->grasp_size() > 0, has_putaway = sol->putaway_size() > 0;
    sol->set_feasible(has_grasp && has_putaway);
    if (!has_grasp) {
      sol->set_reason(Summarise("grasp", sol->grasp_rejected()));
    } else if (!has_putaway) {
      sol->set_reason(Summarise("put-down", sol->putaway_rejected()));
    }
  };

  // Each workpiece writes only its own pre-allocated WorkpieceSolution.
  concurrency::ParallelFor(n, options_.threads, solve_one);
  response.set_solve_ms(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  out->Swap(&response);
}

}  // namespace cellplan::ik
