#include "services/ik/lib/solve_workpieces.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string_view>
#include <map>
#include <mutex>
#include <set>
#include <vector>

#include "common/concurrency/task_pool.h"
#include "common/config/scene.h"
#include "common/kinematics/cartesian_line.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "common/collision/present_piece.h"
#include "common/status/status.h"

namespace cellplan::ik {
namespace {

using cellplan::v1::IkCandidate;
using cellplan::v1::IkRejection;
using cellplan::v1::RejectReason;
using google::protobuf::RepeatedPtrField;

// Deadline and reply size are checked after this many pose steps (a few ms of work).
constexpr int kStepsPerCheck = 8;
// In memory a reply's messages take about this many times their serialised size.
constexpr uint64_t kInMemoryFactor = 3;

// The reply size and memory as the reply grows, shared by the threads of one call.
class ReplyMeter {
 public:
  ReplyMeter(const SolveLimits& limits, uint64_t pose_steps) : limits_(limits), total_steps_(pose_steps) {}
  // Called by each thread after a batch of pose steps with the bytes it added.
  void Add(uint64_t bytes, int steps) {
    const uint64_t now = bytes_.fetch_add(bytes) + bytes;
    const uint64_t done = steps_.fetch_add(steps) + steps;
    if (now > limits_.max_reply_bytes) {
      throw StatusError(Status{StatusCode::kResourceExhausted,
                               "the reply passed the payload limit of " +
                                   std::to_string(limits_.max_reply_bytes >> 20) + " MiB after " +
                                   std::to_string(done) + " of " + std::to_string(total_steps_) +
                                   " pose steps; ask for fewer poses or symmetry steps",
                               "workpieces"});
    }
    if (limits_.memory) {
      std::lock_guard<std::mutex> lock(mu_);
      const uint64_t want = now * kInMemoryFactor;
      if (want > held_bytes_) {
        // Grow in steps of at least 256 KiB so the budget is not touched for every batch.
        const uint64_t step = std::max<uint64_t>(want - held_bytes_, 256u << 10);
        limits::Reservation more;
        Status s = limits_.memory->TryReserve(step, "the IK reply being built", &more);
        if (!s.ok()) {
          s.field = "workpieces";
          throw StatusError(s);
        }
        extra_.push_back(std::move(more));
        held_bytes_ += step;
      }
    }
  }
  void CheckDeadline(int workpiece, int n) const {
    if (limits_.cancel && limits_.cancel->load(std::memory_order_relaxed)) {
      throw StatusError(Status{StatusCode::kCancelled,
                               "cancelled by the caller after " + std::to_string(steps_.load()) +
                                   " of " + std::to_string(total_steps_) + " pose steps (in workpiece " +
                                   std::to_string(workpiece) + " of " + std::to_string(n) + ")",
                               ""});
    }
    if (std::chrono::steady_clock::now() >= limits_.deadline) {
      throw StatusError(Status{StatusCode::kDeadlineExceeded,
                               "deadline passed after " + std::to_string(steps_.load()) + " of " +
                                   std::to_string(total_steps_) + " pose steps (in workpiece " +
                                   std::to_string(workpiece) + " of " + std::to_string(n) + ")",
                               ""});
    }
  }

 private:
  const SolveLimits& limits_;
  const uint64_t total_steps_;
  std::atomic<uint64_t> bytes_{0}, steps_{0};
  std::mutex mu_;
  uint64_t held_bytes_ = 0;  // reserved so far (under mu_)
  std::vector<limits::Reservation> extra_;
};

struct WorkpieceInput {
  std::vector<Eigen::Isometry3d> grasp;
  std::vector<Eigen::Isometry3d> putaway;
  int symmetry = 1;
  std::string holding;  // type name held while putting down; empty: nothing
  double approach = 0, retreat = 0;  // m; 0 = no such move
  Eigen::Vector3d retreat_direction = Eigen::Vector3d::UnitZ();  // unit, cell frame
};

// One linear move of a candidate: which way, how far, and in which collision contexts it is
// checked (every listed `holding`, each as the segment kind `kinds[i]`: that kind's phase-limited
// pairs, issue #15, apply within the cell's contact zone of the rest pose, as in the path service).
struct LinearCheck {
  const char* name;  // "grasp approach", ...
  bool along_tool_z = true;  // direction: -tool z (approach back-off) or `direction` (retreat)
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  double distance = 0;
  std::vector<std::string> holding;
  std::vector<cellplan::v1::SegmentKind> kinds;  // parallel to `holding`
};

// The tray pieces a grasp candidate touches (the open gripper at the grasp, anything along its
// linear moves): it stays a candidate, usable once they are picked (IkCandidate.blocked_by).
struct TrayCheck {
  const std::vector<collision::PresentPiece>* others = nullptr;  // the tray without this piece
  mutable std::vector<collision::PresentPiece> rest;             // not yet found blocking
  mutable collision::PieceIndex index;                           // rest's broad phase
  mutable std::vector<std::string> blockers;
  void Reset(const collision::CollisionModel& model) const {
    rest = others ? *others : std::vector<collision::PresentPiece>{};
    index = model.IndexPieces(rest);
    blockers.clear();
  }
};

// Tray pieces that the robot touches at x in the context `holding`: added to tray.blockers and
// removed from tray.rest (so each costs one check per configuration while it is not yet a
// blocker). The static cell is not checked here (the caller did).
void CollectBlockers(const CellContext& ctx, const kinematics::Joints& x, const std::string& holding,
                     const TrayCheck& tray) {
  collision::CheckOptions check;
  check.holding = holding;
  check.released = holding.empty();  // the fingers as the path service checks them among the pieces
  check.pieces = &tray.rest;
  check.piece_index = &tray.index;
  check.skip_cell = true;
  static constexpr std::string_view kPrefix = "workpiece:";
  while (!tray.rest.empty()) {
    const collision::CollisionResult hit = ctx.collision->Check(x, check);
    if (!hit.in_collision) return;
    const std::string id = hit.body_b.substr(kPrefix.size());
    tray.blockers.push_back(id);
    std::erase_if(tray.rest, [&](const collision::PresentPiece& p) { return p.id == id; });
    tray.index = ctx.collision->IndexPieces(tray.rest);
  }
}

// The configuration at the far end of the move from q, or a reason. The trace is computed for one
// 2pi variant of a branch (the geometry is the same); each variant's limits are checked by the
// caller.
struct LinearOutcome {
  bool ok = true;
  std::string reason;
  kinematics::Joints end = kinematics::Joints::Zero();
  kinematics::Joints lo = kinematics::Joints::Zero(), hi = kinematics::Joints::Zero();  // offsets
};

// Where the TCP ends the move from q (its pose at q moved `distance` along the move's direction).
Eigen::Isometry3d MoveTarget(const CellContext& ctx, const kinematics::Joints& q, const LinearCheck& m) {
  const Eigen::Vector3d dir =
      m.along_tool_z ? Eigen::Vector3d(-kinematics::ForwardKinematics(ctx.robot, q).linear().col(2))
                     : m.direction;
  return kinematics::Displaced(ctx.robot, q, dir, m.distance);
}

kinematics::LineTrace TraceMove(const CellContext& ctx, const kinematics::Joints& q,
                                const Eigen::Isometry3d& target) {
  kinematics::LineOptions opt;
  opt.check_limits = false;  // per variant, by the caller
  return kinematics::TraceLine(ctx.robot, q, target, opt);
}

// Two moves from one configuration to the same pose within 1 nm (a tool-down grasp's approach and
// its retreat straight up) follow one line: one trace serves both.
bool SameLine(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() <= 1e-9 && a.linear().isApprox(b.linear(), 1e-12);
}

// The phases allowed for context c of move m at a configuration within the contact zone.
uint32_t NearPhases(const LinearCheck& m, size_t c) {
  return c < m.kinds.size() ? collision::PhaseBit(m.kinds[c]) : 0u;
}

// Move m from q along its trace t, checked densely in each of its contexts. `checked`: a move on
// the same trace already found free; m's contexts that it checked with the same pairs (same
// holding, CollisionModel::SamePairs for their phases) cannot differ and are not checked again,
// nor are their blockers collected again (the same configurations, in the same context).
LinearOutcome CheckLinear(const CellContext& ctx, const kinematics::Joints& q, const LinearCheck& m,
                          const kinematics::LineTrace& t, const TrayCheck& tray,
                          const LinearCheck* checked = nullptr) {
  LinearOutcome out;
  out.end = q;
  if (m.distance <= 0) return out;
  if (!t.ok) {
    out.ok = false;
    out.reason = std::string(m.name) + ": " + t.reason;
    return out;
  }
  std::vector<size_t> contexts;
  for (size_t c = 0; c < m.holding.size(); ++c) {
    bool done = false;
    for (size_t d = 0; checked && !done && d < checked->holding.size(); ++d) {
      done = checked->holding[d] == m.holding[c] &&
             ctx.collision->SamePairs(m.holding[c], NearPhases(m, c), NearPhases(*checked, d));
    }
    if (!done) contexts.push_back(c);
  }
  // Densely: every traced configuration (2 mm of TCP) and no joint more than 0.5 deg between
  // two checked ones, as the path service's dense check.
  collision::CollisionResult hit;
  std::string context;
  // The line keeps the orientation: the held piece is as far from its rest pose as the TCP.
  const Eigen::Vector3d rest = kinematics::ForwardKinematics(ctx.robot, q).translation();
  const double zone = ctx.collision->cell().contact_zone;
  const bool free = contexts.empty() || kinematics::VisitDense(t, 0.5 * M_PI / 180, [&](const kinematics::Joints& x) {
    const bool near =
        (kinematics::ForwardKinematics(ctx.robot, x).translation() - rest).norm() <= zone;
    for (const size_t c : contexts) {
      const std::string& h = m.holding[c];
      collision::CheckOptions o;
      o.holding = h;
      if (near) o.allow_phases = NearPhases(m, c);
      hit = ctx.collision->Check(x, o);
      if (hit.in_collision) {
        context = h.empty() ? "gripper open" : "holding " + h;
        return false;
      }
      if (!tray.rest.empty()) CollectBlockers(ctx, x, h, tray);
    }
    return true;
  });
  if (!free) {
    out.ok = false;
    out.reason = std::string(m.name) + ": collision: " + hit.body_a + " with " + hit.body_b + " (" +
                 context + ")";
    return out;
  }
  out.end = t.q.back();
  out.lo = out.hi = kinematics::Joints::Zero();
  for (const auto& x : t.q) {
    out.lo = out.lo.cwiseMin(x - q);
    out.hi = out.hi.cwiseMax(x - q);
  }
  return out;
}

// A variant q of the traced branch keeps the move inside the joint limits.
bool VariantWithinLimits(const CellContext& ctx, const kinematics::Joints& q, const LinearOutcome& o) {
  return ((q + o.lo).array() >= ctx.robot.lower.array()).all() &&
         ((q + o.hi).array() <= ctx.robot.upper.array()).all();
}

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
                     const LinearCheck& approach, const LinearCheck& retreat, const TrayCheck& tray,
                     RepeatedPtrField<IkCandidate>* out, RepeatedPtrField<IkRejection>* rejected,
                     ReplyMeter& meter, int workpiece, int n) {
  // Serialised bytes added since the last check: a config is dof doubles plus tags; a candidate
  // or rejection adds a few varints (and the detail text).
  const uint64_t config_bytes = 9 * static_cast<uint64_t>(kinematics::kDof) + 4;
  uint64_t added = 0;
  int steps = 0;
  for (size_t p = 0; p < poses.size(); ++p) {
    for (int k = 0; k < symmetry; ++k) {
      if (steps == kStepsPerCheck) {
        meter.Add(added, steps);
        meter.CheckDeadline(workpiece, n);
        added = 0;
        steps = 0;
      }
      ++steps;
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
        added += 12 + r.detail.size();
        if (r.reason != kinematics::IkRejectReason::kOutOfReach) {
          kinematics::JointsToProto(r.q, rej->mutable_config());
          added += config_bytes;
        }
      }
      // Solutions of one branch are consecutive 2pi variants: one collision check per branch.
      size_t i = 0;
      while (i < ik.solutions.size()) {
        size_t j = i;
        while (j < ik.solutions.size() && ik.solutions[j].branch == ik.solutions[i].branch) ++j;
        // A put-down is the rest pose of the put approach: its phase-limited pairs (the held
        // piece on the fixture, issue #15) apply there.
        collision::CheckOptions check;
        check.holding = holding;
        check.allow_phases =
            holding.empty() ? 0u : collision::PhaseBit(cellplan::v1::SEGMENT_KIND_PUT_APPROACH);
        const collision::CollisionResult c = ctx.collision->Check(ik.solutions[i].q, check);
        if (c.in_collision) {
          IkRejection* rej = rejected->Add();
          rej->set_pose_index(static_cast<uint32_t>(p));
          rej->set_symmetry_step(static_cast<uint32_t>(k));
          rej->set_branch(ik.solutions[i].branch);
          rej->set_reason(c.self_collision ? cellplan::v1::SELF_COLLISION
                                           : cellplan::v1::CELL_COLLISION);
          rej->set_detail("collision: " + c.body_a + " with " + c.body_b);
          kinematics::JointsToProto(ik.solutions[i].q, rej->mutable_config());
          added += 12 + rej->detail().size() + config_bytes;
        } else {
          const kinematics::Joints& q0 = ik.solutions[i].q;
          tray.Reset(*ctx.collision);
          if (!tray.rest.empty()) CollectBlockers(ctx, q0, holding, tray);
          const Eigen::Isometry3d to_in = MoveTarget(ctx, q0, approach);
          const kinematics::LineTrace line_in =
              approach.distance > 0 ? TraceMove(ctx, q0, to_in) : kinematics::LineTrace{};
          const LinearOutcome in = CheckLinear(ctx, q0, approach, line_in, tray);
          LinearOutcome away;
          if (in.ok && retreat.distance > 0) {
            const Eigen::Isometry3d to_away = MoveTarget(ctx, q0, retreat);
            away = approach.distance > 0 && SameLine(to_in, to_away)
                       ? CheckLinear(ctx, q0, retreat, line_in, tray, &approach)
                       : CheckLinear(ctx, q0, retreat, TraceMove(ctx, q0, to_away), tray);
          } else if (in.ok) {
            away = CheckLinear(ctx, q0, retreat, kinematics::LineTrace{}, tray);
          }
          std::sort(tray.blockers.begin(), tray.blockers.end());
          const auto reject_linear = [&](const kinematics::Joints& q, const std::string& why) {
            IkRejection* rej = rejected->Add();
            rej->set_pose_index(static_cast<uint32_t>(p));
            rej->set_symmetry_step(static_cast<uint32_t>(k));
            rej->set_branch(ik.solutions[i].branch);
            rej->set_reason(cellplan::v1::LINEAR_MOVE);
            rej->set_detail(why);
            kinematics::JointsToProto(q, rej->mutable_config());
            added += 12 + why.size() + config_bytes;
          };
          if (!in.ok || !away.ok) {
            reject_linear(q0, in.ok ? away.reason : in.reason);
            i = j;
            continue;
          }
          out->Reserve(out->size() + static_cast<int>(j - i));
          for (size_t s = i; s < j; ++s) {
            const kinematics::Joints& q = ik.solutions[s].q;
            if (!VariantWithinLimits(ctx, q, in) || !VariantWithinLimits(ctx, q, away)) {
              reject_linear(q, std::string(VariantWithinLimits(ctx, q, in) ? retreat.name
                                                                           : approach.name) +
                                   ": leaves the joint limits");
              continue;
            }
            IkCandidate* cand = out->Add();
            kinematics::JointsToProto(q, cand->mutable_config());
            cand->set_pose_index(static_cast<uint32_t>(p));
            cand->set_symmetry_step(static_cast<uint32_t>(k));
            cand->set_branch(static_cast<uint32_t>(ik.solutions[s].branch));
            // The 2pi variant's own ends: the traced offsets carried over.
            if (approach.distance > 0)
              kinematics::JointsToProto(q + (in.end - q0), cand->mutable_approach_config());
            if (retreat.distance > 0)
              kinematics::JointsToProto(q + (away.end - q0), cand->mutable_retreat_config());
            added += 3 * config_bytes + 10;
            for (const std::string& b : tray.blockers) {
              cand->add_blocked_by(b);
              added += b.size() + 2;
            }
          }
        }
        i = j;
      }
    }
  }
  meter.Add(added, steps);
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
    if (reason == cellplan::v1::SELF_COLLISION || reason == cellplan::v1::CELL_COLLISION ||
        reason == cellplan::v1::LINEAR_MOVE) {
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

void ReadLinear(const cellplan::v1::LinearMoves& m, const std::string& field, WorkpieceInput* in) {
  const auto distance = [&](double v, const std::string& f) {
    if (!std::isfinite(v) || v < 0 || v > 1)
      ThrowInvalidArgument(f, "must be a distance in metres, 0..1 (0 = no such move)");
    return v;
  };
  in->approach = distance(m.approach(), field + ".approach");
  in->retreat = distance(m.retreat(), field + ".retreat");
  if (m.retreat_direction_size() != 0) {
    if (m.retreat_direction_size() != 3)
      ThrowInvalidArgument(field + ".retreat_direction", "must be 3 numbers (x, y, z)");
    const Eigen::Vector3d d(m.retreat_direction(0), m.retreat_direction(1), m.retreat_direction(2));
    if (!d.allFinite() || d.norm() < 1e-9)
      ThrowInvalidArgument(field + ".retreat_direction", "must be finite and non-zero");
    in->retreat_direction = d.normalized();
  } else if (in->retreat > 0) {
    ThrowInvalidArgument(field + ".retreat_direction", "is required when retreat > 0");
  }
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
  SolveLimits limits;
  limits.deadline = deadline;
  limits.cancel = cancel;
  SolveInto(request, out, limits);
}

void WorkpieceSolver::SolveInto(const cellplan::v1::SolveWorkpiecesRequest& request,
                                cellplan::v1::SolveWorkpiecesResponse* out, const SolveLimits& limits) {
  const auto t0 = std::chrono::steady_clock::now();
  // The caps first, on counts only: an oversized request costs nothing before it is refused.
  const auto over_cap = [](const std::string& field, uint64_t count, const char* what, uint64_t cap) {
    throw StatusError(Status{StatusCode::kResourceExhausted,
                             std::to_string(count) + " " + what + "; at most " + std::to_string(cap) +
                                 " per request",
                             field});
  };
  if (request.workpieces_size() > kMaxIkWorkpieces)
    over_cap("workpieces", request.workpieces_size(), "workpieces", kMaxIkWorkpieces);
  uint64_t pose_steps = 0;
  for (int w = 0; w < request.workpieces_size(); ++w) {
    const cellplan::v1::WorkpieceRequest& wp = request.workpieces(w);
    const std::string f = "workpieces[" + std::to_string(w) + "]";
    if (wp.grasp_poses_size() > kMaxIkPosesPerSide)
      over_cap(f + ".grasp_poses", wp.grasp_poses_size(), "grasp poses", kMaxIkPosesPerSide);
    if (wp.putaway_poses_size() > kMaxIkPosesPerSide)
      over_cap(f + ".putaway_poses", wp.putaway_poses_size(), "put-down poses", kMaxIkPosesPerSide);
    if (wp.symmetry() > kMaxIkSymmetry)
      over_cap(f + ".symmetry", wp.symmetry(), "symmetry steps", kMaxIkSymmetry);
    pose_steps += static_cast<uint64_t>(wp.grasp_poses_size() + wp.putaway_poses_size()) *
                  std::max<uint32_t>(1, wp.symmetry());
  }
  if (pose_steps > kMaxIkPoseSteps)
    over_cap("workpieces", pose_steps, "pose steps (poses x symmetry, all workpieces)", kMaxIkPoseSteps);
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
    ReadLinear(wp.linear(), f + ".linear", &in);
  }

  // The tray: every piece lying there at the start; each workpiece's grasps are checked against
  // the others (by id; a tray piece that is not a workpiece of the request never leaves).
  const std::vector<collision::PresentPiece> tray =
      collision::PresentPiecesFromProto(request.tray(), ctx->cell, "tray");
  std::vector<std::vector<collision::PresentPiece>> tray_others(n);
  if (!tray.empty()) {
    for (int w = 0; w < n; ++w)
      for (const auto& p : tray)
        if (p.id != request.workpieces(w).id()) tray_others[w].push_back(p);
  }

  // Built in a local and swapped in, so that `out` is untouched when this throws.
  cellplan::v1::SolveWorkpiecesResponse response;
  response.set_cell_hash(ctx->hash);
  for (int w = 0; w < n; ++w) response.add_workpieces()->set_id(request.workpieces(w).id());

  ReplyMeter meter(limits, pose_steps);
  const auto solve_one = [&](int w) {
    meter.CheckDeadline(w, n);
    cellplan::v1::WorkpieceSolution* sol = response.mutable_workpieces(w);
    const WorkpieceInput& in = inputs[w];
    // Grasp approach with the gripper open; the retreat holding the piece, and also open-handed:
    // a put-back (the carry move failed) goes down it holding and up it again empty.
    namespace pb = cellplan::v1;
    const LinearCheck grasp_in{"grasp approach", true, {}, in.approach, {""},
                               {pb::SEGMENT_KIND_GRASP_APPROACH}};
    const LinearCheck grasp_out{"grasp retreat", false, in.retreat_direction, in.retreat,
                                {in.holding, ""},
                                {pb::SEGMENT_KIND_GRASP_RETREAT, pb::SEGMENT_KIND_PUT_RETREAT}};
    const LinearCheck put_in{"put-down approach", true, {}, in.approach, {in.holding},
                             {pb::SEGMENT_KIND_PUT_APPROACH}};
    const LinearCheck put_out{"put-down retreat", false, in.retreat_direction, in.retreat, {""},
                              {pb::SEGMENT_KIND_PUT_RETREAT}};
    TrayCheck grasp_tray, no_tray;
    grasp_tray.others = &tray_others[w];
    SolveCandidates(*ctx, in.grasp, in.symmetry, "", opt, grasp_in, grasp_out, grasp_tray,
                    sol->mutable_grasp(), sol->mutable_grasp_rejected(), meter, w, n);
    SolveCandidates(*ctx, in.putaway, in.symmetry, in.holding, opt, put_in, put_out, no_tray,
                    sol->mutable_putaway(), sol->mutable_putaway_rejected(), meter, w, n);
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
