#include "gateway/plan_orchestrator.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "common/kinematics/robot_proto.h"
#include "common/motion/motion_time.h"
#include "gateway/plan_scene.h"
#include "gateway/pose_math.h"
#include "gateway/segment_call.h"

namespace cellplan::gateway {
namespace {

namespace pb = cellplan::v1;

// A put-back with no dwell still takes this long, so that t increases within the segment.
constexpr double kMinPutBackS = 1e-3;

double MsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// A small per-plan thread pool: threads are started on demand up to `max_threads`; jobs still
// queued when the pool is destroyed are dropped (their results are no longer wanted), running
// ones are joined (each is bounded by the plan's deadline).
class Pool {
 public:
  explicit Pool(int max_threads) : max_threads_(std::max(1, max_threads)) {}
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
      jobs_.clear();
    }
    cv_.notify_all();
    for (auto& t : threads_) t.join();
  }
  void Submit(std::function<void()> job) {
    std::lock_guard<std::mutex> lock(mu_);
    jobs_.push_back(std::move(job));
    // Idle threads count as idle until they wake, so compare with the queue: a burst of jobs
    // submitted faster than one idle thread wakes must still start threads, or it runs serially.
    if (jobs_.size() > static_cast<size_t>(idle_) && static_cast<int>(threads_.size()) < max_threads_)
      threads_.emplace_back([this] { Loop(); });
    cv_.notify_one();
  }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lock(mu_);
    for (;;) {
      ++idle_;
      cv_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
      --idle_;
      if (stop_) return;
      auto job = std::move(jobs_.front());
      jobs_.pop_front();
      lock.unlock();
      job();
      lock.lock();
    }
  }
  const int max_threads_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  std::vector<std::thread> threads_;
  int idle_ = 0;
  bool stop_ = false;
};

// A node of the pick graph: the start, the end, or one candidate configuration of a workpiece.
struct Node {
  pb::SeqNode::Kind kind = pb::SeqNode::START;
  int wp = -1;        // index into the task's workpieces
  uint32_t cand = 0;  // index into that workpiece's IK grasp / putaway candidates
  bool operator==(const Node& o) const {
    return kind == o.kind && wp == o.wp && (wp < 0 || cand == o.cand);
  }
};

struct Arc {
  Node from, to;
};

// A sequencing error that ends the plan, as opposed to "no order satisfies the rules".
bool IsFatal(const Status& s, Clock::time_point deadline) {
  if (Clock::now() >= deadline) return true;
  switch (s.code) {
    case StatusCode::kFailedPrecondition:  // every order is forbidden
    case StatusCode::kAborted:
    case StatusCode::kOutOfRange:
      return false;
    default:
      return true;
  }
}

// "workpieces[0].grasp_poses[1]" of a one-batch call -> "task.workpieces[7].grasp_poses[1]".
std::string GlobalField(const std::string& field, const std::vector<int>& batch) {
  const std::string prefix = "workpieces[";
  if (field.rfind(prefix, 0) != 0) return field;
  size_t close = field.find(']');
  if (close == std::string::npos) return field;
  size_t local = 0;
  try {
    local = std::stoul(field.substr(prefix.size(), close - prefix.size()));
  } catch (...) {
    return field;
  }
  if (local >= batch.size()) return field;
  return "task.workpieces[" + std::to_string(batch[local]) + "]" + field.substr(close + 1);
}

struct SegmentResult {
  Node from, to;
  bool done = false;
  Status status;  // not OK: failed, for the reason in `message`
  bool no_path = false;  // the failure is the path service's typed verdict on this move
  pb::Segment segment;
};

// A failed segment that ends the plan (transport, bad input, the deadline), as opposed to a move
// the path service found no path for, which is forbidden and re-sequenced around.
bool IsFatal(const SegmentResult& r, Clock::time_point deadline) {
  return !r.no_path || Clock::now() >= deadline;
}

class PlanRun {
 public:
  PlanRun(const pb::PlanRequest& request, Clock::time_point deadline, Backends& backends,
          const EventSink& sink, const OrchestratorOptions& options, const PlanScene& scene)
      : scene_(scene),
        req_(request),
        task_(request.task()),
        deadline_(deadline),
        backends_(backends),
        sink_(sink),
        options_(options),
        t_begin_(Clock::now()) {}

  Status Run() {
    Status s = Validate();
    if (!s.ok()) return s;
    pb::PlanEvent accepted;
    accepted.mutable_accepted()->set_workpieces(task_.workpieces_size());
    sink_(accepted);
    s = SolveIk();
    if (!s.ok()) return s;
    s = PlanPicks();
    if (!s.ok()) return s;
    EmitSummary();
    return Status::Ok();
  }

 private:
  // ---- input ----
  Status Validate() {
    try {
      robot_ = kinematics::RobotFromProto(req_.robot(), "robot");
      start_ = kinematics::JointsFromProto(task_.start(), "task.start");
      end_ = kinematics::JointsFromProto(task_.end(), "task.end");
    } catch (const StatusError& e) {
      return e.status();
    }
    const int n = task_.workpieces_size();
    if (n > options_.max_workpieces)
      return InvalidArgument("task.workpieces", std::to_string(n) + " workpieces; at most " +
                                                    std::to_string(options_.max_workpieces) +
                                                    " per plan");
    if (task_.grasp_dwell_s() < 0 || task_.putaway_dwell_s() < 0 ||
        !std::isfinite(task_.grasp_dwell_s()) || !std::isfinite(task_.putaway_dwell_s()))
      return InvalidArgument("task.grasp_dwell_s", "dwell times must be finite and >= 0");
    std::string first_type =
        req_.cell().workpiece_types_size() > 0 ? req_.cell().workpiece_types(0).name() : "";
    for (int i = 0; i < n; ++i) {
      const auto& w = task_.workpieces(i);
      const std::string f = "task.workpieces[" + std::to_string(i) + "]";
      if (w.id().empty()) return InvalidArgument(f + ".id", "workpiece id must not be empty");
      if (!index_.emplace(w.id(), i).second)
        return InvalidArgument(f + ".id", "duplicate workpiece id '" + w.id() + "'");
      if (w.grasp_poses_size() == 0) return InvalidArgument(f + ".grasp_poses", "no grasp pose");
      if (w.putaway_poses_size() == 0)
        return InvalidArgument(f + ".putaway_poses", "no put-down pose");
      types_.push_back(w.type().empty() ? first_type : w.type());
    }
    for (int i = 0; i < task_.precedence_size(); ++i) {
      const auto& p = task_.precedence(i);
      const std::string f = "task.precedence[" + std::to_string(i) + "]";
      if (!index_.count(p.before()))
        return InvalidArgument(f + ".before", "unknown workpiece id '" + p.before() + "'");
      if (!index_.count(p.after()))
        return InvalidArgument(f + ".after", "unknown workpiece id '" + p.after() + "'");
    }
    solutions_.resize(n);
    feasible_.assign(n, false);
    return Status::Ok();
  }

  // ---- IK: one call per batch of workpieces, all at once ----
  Status SolveIk() {
    const Clock::time_point t0 = Clock::now();
    const int n = task_.workpieces_size();
    const int batch = std::max(1, options_.ik_batch);
    struct BatchResult {
      std::vector<int> wps;
      Status status;
      pb::SolveWorkpiecesResponse response;
      bool done = false;
    };
    std::vector<std::shared_ptr<BatchResult>> batches;
    for (int b = 0; b < n; b += batch) {
      auto r = std::make_shared<BatchResult>();
      for (int i = b; i < std::min(n, b + batch); ++i) r->wps.push_back(i);
      batches.push_back(r);
    }
    std::mutex mu;
    std::condition_variable cv;
    {
      Pool pool(options_.max_parallel_calls);
      for (auto& r : batches) {
        pool.Submit([&, r] {
          pb::SolveWorkpiecesRequest call;
          scene_.Fill(&call);
          for (int i : r->wps) {
            const auto& w = task_.workpieces(i);
            auto* out = call.add_workpieces();
            out->set_id(w.id());
            out->set_type(types_[i]);
            *out->mutable_grasp_poses() = w.grasp_poses();
            *out->mutable_putaway_poses() = w.putaway_poses();
            out->set_symmetry(w.symmetry());
          }
          pb::SolveWorkpiecesResponse response;
          Status s = backends_.SolveWorkpieces(call, &response, deadline_);
          std::lock_guard<std::mutex> lock(mu);
          r->status = s;
          r->response = std::move(response);
          r->done = true;
          cv.notify_all();
        });
      }
      // Stream ik_done in completion order; the first error ends the plan.
      std::vector<bool> emitted(batches.size(), false);
      size_t remaining = batches.size();
      std::unique_lock<std::mutex> lock(mu);
      while (remaining > 0) {
        cv.wait(lock, [&] {
          for (size_t b = 0; b < batches.size(); ++b)
            if (batches[b]->done && !emitted[b]) return true;
          return false;
        });
        for (size_t b = 0; b < batches.size(); ++b) {
          if (!batches[b]->done || emitted[b]) continue;
          emitted[b] = true;
          --remaining;
          auto& r = *batches[b];
          if (!r.status.ok()) {
            Status s = r.status;
            s.field = GlobalField(s.field, r.wps);
            s.message = "ik: " + s.message;
            return s;  // the pool drops queued batches and joins running ones
          }
          if (r.response.workpieces_size() != static_cast<int>(r.wps.size()))
            return {StatusCode::kInternal, "ik answered " +
                                               std::to_string(r.response.workpieces_size()) +
                                               " workpieces for a batch of " +
                                               std::to_string(r.wps.size()), ""};
          for (size_t k = 0; k < r.wps.size(); ++k) {
            const int i = r.wps[k];
            solutions_[i] = r.response.workpieces(static_cast<int>(k));
            feasible_[i] = solutions_[i].feasible() && solutions_[i].grasp_size() > 0 &&
                           solutions_[i].putaway_size() > 0;
            // The event carries the candidates handed to the sequencer, not every 2pi variant.
            if (feasible_[i]) {
              lock.unlock();
              Prune(solutions_[i].mutable_grasp());
              Prune(solutions_[i].mutable_putaway());
              lock.lock();
            }
            pb::PlanEvent e;
            *e.mutable_ik_done()->mutable_workpiece() = solutions_[i];
            lock.unlock();
            sink_(e);
            lock.lock();
          }
        }
      }
    }
    for (int i = 0; i < n; ++i) {
      if (feasible_[i]) continue;
      std::string reason = solutions_[i].reason();
      if (reason.empty())
        reason = solutions_[i].grasp_size() == 0 ? "no valid grasp configuration"
                                                 : "no valid put-down configuration";
      Drop(i, reason);
    }
    timing_.set_ik_ms(MsBetween(t0, Clock::now()));
    return Status::Ok();
  }

  double TimeFromStart(const pb::JointConfig& c) const {
    kinematics::Joints q;
    for (int j = 0; j < kinematics::kDof; ++j) q[j] = c.q_size() > j ? c.q(j) : 0.0;
    return motion::MoveTime(std::span<const double>(start_.data(), kinematics::kDof),
                            std::span<const double>(q.data(), kinematics::kDof),
                            std::span<const double>(robot_.v_max.data(), kinematics::kDof),
                            std::span<const double>(robot_.a_max.data(), kinematics::kDof));
  }

  // See OrchestratorOptions::same_turn_as_start.
  bool SameTurnAsStart(const pb::JointConfig& c) const {
    for (int j = 1; j <= 4; ++j) {
      const double q = c.q_size() > j ? c.q(j) : 0.0;
      const double d = std::abs(q - start_[j]);
      if (d > M_PI + 1e-9) return false;
      if (d > M_PI - 1e-9 && !(q > -M_PI && q <= M_PI + 1e-12)) return false;
    }
    return true;
  }

  void KeepSameTurn(google::protobuf::RepeatedPtrField<pb::IkCandidate>* cands) const {
    google::protobuf::RepeatedPtrField<pb::IkCandidate> kept;
    for (const auto& c : *cands)
      if (SameTurnAsStart(c.config())) *kept.Add() = c;
    if (!kept.empty()) cands->Swap(&kept);
  }

  void Prune(google::protobuf::RepeatedPtrField<pb::IkCandidate>* cands) const {
    if (options_.same_turn_as_start) KeepSameTurn(cands);
    const int limit = options_.max_candidates;
    if (limit <= 0 || cands->size() <= limit) return;
    std::vector<std::pair<double, int>> scored;
    for (int k = 0; k < cands->size(); ++k) scored.push_back({TimeFromStart((*cands)[k].config()), k});
    std::stable_sort(scored.begin(), scored.end());
    std::vector<int> keep;
    std::set<uint32_t> branches;
    for (const auto& [t, k] : scored)  // the best of each branch first
      if (static_cast<int>(keep.size()) < limit && branches.insert((*cands)[k].branch()).second)
        keep.push_back(k);
    for (const auto& [t, k] : scored)
      if (static_cast<int>(keep.size()) < limit && std::find(keep.begin(), keep.end(), k) == keep.end())
        keep.push_back(k);
    std::sort(keep.begin(), keep.end());
    google::protobuf::RepeatedPtrField<pb::IkCandidate> kept;
    for (int k : keep) *kept.Add() = (*cands)[k];
    cands->Swap(&kept);
  }

  void Drop(int wp, const std::string& reason) {
    if (dropped_.count(wp)) return;
    dropped_.insert(wp);
    auto* u = unreachable_.Add();
    u->set_workpiece(task_.workpieces(wp).id());
    u->set_reason(reason);
  }

  // ---- nodes ----
  const pb::JointConfig& Config(const Node& n) const {
    switch (n.kind) {
      case pb::SeqNode::START: return task_.start();
      case pb::SeqNode::END: return task_.end();
      case pb::SeqNode::GRASP: return solutions_[n.wp].grasp(n.cand).config();
      default: return solutions_[n.wp].putaway(n.cand).config();
    }
  }
  std::string Label(const Node& n) const {
    switch (n.kind) {
      case pb::SeqNode::START: return "start";
      case pb::SeqNode::END: return "end";
      case pb::SeqNode::GRASP: return "grasp:" + task_.workpieces(n.wp).id();
      default: return "putaway:" + task_.workpieces(n.wp).id();
    }
  }
  std::string Key(const Node& n) const {
    return Label(n) + (n.wp >= 0 ? "#" + std::to_string(n.cand) : "");
  }
  // Candidate indices of one workpiece as sent to the sequencer.
  struct Sent {
    std::vector<uint32_t> grasp, putaway;
  };

  // ---- sequencing ----
  // Orders `remaining` starting from `at` (the start, or the put-down where the streamed prefix
  // ends). Arcs out of `at` become arcs out of START; arcs touching finished work are left out.
  // The chosen order goes to `event` (a SequenceChosen), for the caller to stream once settled.
  // Candidates left out (Exclude) are not sent; `sent` maps the request's candidate indices back.
  // `held`: the workpiece in the gripper at `at` (-1: none). `first`: a grasp the order must begin
  // with (the first pick, committed early), or null.
  Status Sequence(const Node& at, const std::vector<int>& remaining, uint32_t round,
                  std::vector<Node>* path, pb::PlanEvent* event, int held,
                  const Node* first = nullptr) {
    pb::SequenceRequest call;
    *call.mutable_start() = Config(at);
    *call.mutable_end() = task_.end();
    for (int j = 0; j < kinematics::kDof; ++j) {
      call.add_v_max(robot_.v_max[j]);
      call.add_a_max(robot_.a_max[j]);
    }
    call.set_grasp_dwell_s(task_.grasp_dwell_s());
    call.set_putaway_dwell_s(task_.putaway_dwell_s());
    std::set<int> in(remaining.begin(), remaining.end());
    std::map<int, Sent> sent;
    for (int i : remaining) {
      auto* w = call.add_workpieces();
      w->set_id(task_.workpieces(i).id());
      Sent& m = sent[i];
      for (uint32_t c = 0; c < static_cast<uint32_t>(solutions_[i].grasp_size()); ++c) {
        const Node n{pb::SeqNode::GRASP, i, c};
        if (excluded_.count(Key(n)) && !(n == at) && !(first && n == *first)) continue;
        m.grasp.push_back(c);
        *w->add_grasp() = solutions_[i].grasp(c).config();
      }
      for (uint32_t c = 0; c < static_cast<uint32_t>(solutions_[i].putaway_size()); ++c) {
        if (excluded_.count(Key(Node{pb::SeqNode::PUTAWAY, i, c}))) continue;
        m.putaway.push_back(c);
        *w->add_putaway() = solutions_[i].putaway(c).config();
      }
    }
    // Our node as the request's; false when it was not sent.
    auto to_sent = [&](const Node& n, pb::SeqNode* out) {
      out->set_kind(n.kind);
      if (n.wp < 0) return true;
      const auto it = sent.find(n.wp);
      if (it == sent.end()) return false;
      const auto& list = n.kind == pb::SeqNode::GRASP ? it->second.grasp : it->second.putaway;
      const auto pos = std::find(list.begin(), list.end(), n.cand);
      if (pos == list.end()) return false;
      out->set_workpiece(task_.workpieces(n.wp).id());
      out->set_candidate(static_cast<uint32_t>(pos - list.begin()));
      return true;
    };
    for (const auto& p : task_.precedence()) {
      if (in.count(index_.at(p.before())) && in.count(index_.at(p.after())))
        *call.add_precedence() = p;
    }
    // A held workpiece comes first, by the grasp that holds it (a zero move from the start); so
    // does a committed first pick.
    const bool holding = held >= 0 && at.kind == pb::SeqNode::GRASP && at.wp == held;
    if (holding) first = &at;
    if (first) {
      for (int i : remaining) {
        if (i == first->wp) continue;
        auto* p = call.add_precedence();
        p->set_before(task_.workpieces(first->wp).id());
        p->set_after(task_.workpieces(i).id());
      }
      for (uint32_t c : sent[first->wp].grasp) {
        if (c == first->cand) continue;
        auto* f = call.add_forbidden();
        f->mutable_from()->set_kind(pb::SeqNode::START);
        to_sent(Node{pb::SeqNode::GRASP, first->wp, c}, f->mutable_to());
      }
    }
    const auto& o = req_.options();
    call.set_solver(pb::SOLVER_AUTO);
    call.set_time_budget_ms(o.sequencing_budget_ms() > 0 ? o.sequencing_budget_ms()
                                                         : options_.default_sequencing_budget_ms);
    call.set_seed(o.seed());
    std::vector<Arc> arcs = forbidden_;
    arcs.insert(arcs.end(), conn_forbidden_.begin(), conn_forbidden_.end());
    for (const Arc& a : arcs) {
      Node from = a.from;
      if (from == at && !holding) from = Node{};  // START
      else if (from.kind == pb::SeqNode::START || !in.count(from.wp)) continue;
      if (a.to.kind != pb::SeqNode::END && !in.count(a.to.wp)) continue;
      pb::ForbiddenArc f;
      if (!to_sent(from, f.mutable_from()) || !to_sent(a.to, f.mutable_to())) continue;
      *call.add_forbidden() = std::move(f);
    }

    const Clock::time_point t0 = Clock::now();
    pb::SequenceResponse response;
    Status s = backends_.Sequence(call, &response, deadline_);
    sequencing_ms_ += MsBetween(t0, Clock::now());
    if (!s.ok()) {
      s.message = "sequencing: " + s.message;
      return s;
    }
    const int n = response.order_size();
    if (n != static_cast<int>(remaining.size()) || response.grasp_index_size() != n ||
        response.putaway_index_size() != n)
      return {StatusCode::kInternal, "sequencing answered an order of " + std::to_string(n) +
                                         " for " + std::to_string(remaining.size()) +
                                         " workpieces", ""};
    event->Clear();
    auto* chosen = event->mutable_sequence();
    path->clear();
    path->push_back(at);
    std::set<int> seen;
    for (int k = 0; k < n; ++k) {
      auto it = index_.find(response.order(k));
      if (it == index_.end() || !in.count(it->second) || !seen.insert(it->second).second)
        return {StatusCode::kInternal,
                "sequencing answered an unknown or repeated workpiece '" + response.order(k) + "'",
                ""};
      const int i = it->second;
      const Sent& m = sent[i];
      if (response.grasp_index(k) >= m.grasp.size() || response.putaway_index(k) >= m.putaway.size())
        return {StatusCode::kInternal, "sequencing chose a candidate index out of range", ""};
      const uint32_t g = m.grasp[response.grasp_index(k)], p = m.putaway[response.putaway_index(k)];
      path->push_back(Node{pb::SeqNode::GRASP, i, g});
      path->push_back(Node{pb::SeqNode::PUTAWAY, i, p});
      chosen->add_order(response.order(k));
      *chosen->add_grasp_configs() = solutions_[i].grasp(g).config();
      *chosen->add_putaway_configs() = solutions_[i].putaway(p).config();
    }
    path->push_back(Node{pb::SeqNode::END});
    chosen->set_sequence_motion_time_s(response.motion_time_s());
    chosen->set_proven_optimal(response.proven_optimal());
    chosen->set_solver(response.stats().solver());
    chosen->set_round(round);
    solver_ = response.stats().solver();
    // Proven for the whole problem only when nothing was taken out of it.
    proven_optimal_ = response.proven_optimal() && forbidden_.empty() && conn_forbidden_.empty() &&
                      excluded_.empty() && (first == nullptr || holding);
    return Status::Ok();
  }

  // ---- connectivity (the path service's roadmap components) ----
  // What is held on the move from -> to: the workpiece's type on a carry move, else "".
  std::string Holding(const Node& from, const Node& to) const {
    return to.kind == pb::SeqNode::PUTAWAY ? types_[to.wp] : std::string();
  }
  static std::string LocKey(const std::string& node_key, const std::string& holding) {
    return node_key + "|" + holding;
  }
  // The component of `n` in context `holding`, if located in a trusted one (0: nothing known).
  uint32_t ComponentOf(const Node& n, const std::string& holding) const {
    const auto it = located_.find(LocKey(Key(n), holding));
    return it == located_.end() ? 0 : it->second;
  }

  // Asks the path service where the given configurations join its roadmaps, each (node,
  // context) once per plan. A failed call or an incomplete roadmap leaves them unknown: the check
  // is an optimisation, the path planner stays the judge.
  void Locate(const std::vector<std::pair<Node, std::string>>& wanted) {
    std::map<std::string, std::vector<Node>> by_holding;
    for (const auto& [n, h] : wanted) {
      if (located_.emplace(LocKey(Key(n), h), 0).second) by_holding[h].push_back(n);
    }
    struct Call {
      std::string holding;
      std::vector<Node> nodes;
      pb::LocateConfigsResponse response;
      Status status;
    };
    std::vector<std::unique_ptr<Call>> calls;
    const size_t parts = static_cast<size_t>(std::max(1, options_.locate_parallel_calls));
    for (auto& [h, nodes] : by_holding) {
      const size_t per = (nodes.size() + parts - 1) / parts;
      for (size_t b = 0; b < nodes.size(); b += per) {
        auto c = std::make_unique<Call>();
        c->holding = h;
        c->nodes.assign(nodes.begin() + b, nodes.begin() + std::min(nodes.size(), b + per));
        calls.push_back(std::move(c));
      }
    }
    if (calls.empty()) return;
    std::mutex mu;
    std::condition_variable cv;
    size_t left = calls.size();
    {
      Pool pool(static_cast<int>(calls.size()));
      for (auto& c : calls) {
        pool.Submit([&, call = c.get()] {
          pb::LocateConfigsRequest request;
          scene_.Fill(&request);
          request.set_holding(call->holding);
          for (const Node& n : call->nodes) *request.add_configs() = Config(n);
          call->status = backends_.LocateConfigs(request, &call->response, deadline_);
          std::lock_guard<std::mutex> lock(mu);
          --left;
          cv.notify_all();
        });
      }
      std::unique_lock<std::mutex> lock(mu);
      cv.wait(lock, [&] { return left == 0; });
    }
    for (const auto& c : calls) {
      if (!c->status.ok() || c->response.locations_size() != static_cast<int>(c->nodes.size()) ||
          !c->response.roadmap_complete())
        continue;
      // Labels of differently built roadmaps (replicas with other options) are not comparable:
      // the first complete answer of a context fixes which roadmap this plan's labels come from.
      const auto fp = roadmap_of_.emplace(c->holding, c->response.roadmap_fingerprint()).first;
      if (fp->second != c->response.roadmap_fingerprint()) continue;
      for (size_t k = 0; k < c->nodes.size(); ++k) {
        const auto& loc = c->response.locations(static_cast<int>(k));
        if (loc.status() == pb::LOCATION_LOCATED && loc.component_size() >= options_.min_component_nodes)
          located_[LocKey(Key(c->nodes[k]), c->holding)] = loc.component();
      }
    }
  }

  // Leaves a candidate out of later orders, unless it is the last of its workpiece's stage.
  bool Exclude(const Node& n) {
    if (n.wp < 0) return false;
    const int size = n.kind == pb::SeqNode::GRASP ? solutions_[n.wp].grasp_size()
                                                  : solutions_[n.wp].putaway_size();
    int usable = 0;
    for (uint32_t c = 0; c < static_cast<uint32_t>(size); ++c)
      usable += excluded_.count(Key(Node{n.kind, n.wp, c})) ? 0 : 1;
    if (usable <= 1) return false;
    return excluded_.insert(Key(n)).second;
  }

  // Locates the configurations of `path` and acts on every move (not yet planned) between two
  // components: a candidate outside the start's empty-handed component is excluded, a carry move
  // between components is forbidden. `*changed`: the order must be chosen again.
  void CheckConnectivity(const std::vector<Node>& path, const Node* pin, bool* changed) {
    *changed = false;
    std::vector<std::pair<Node, std::string>> wanted{{Node{}, ""}};
    std::vector<size_t> moves;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (size_t k = 0; k + 1 < path.size(); ++k) {
        if (path[k] == path[k + 1]) continue;
        const auto it = cache_.find(Key(path[k]) + ">" + Key(path[k + 1]));
        if (it != cache_.end() && !(it->second->done && !it->second->status.ok())) continue;
        moves.push_back(k);
      }
    }
    for (size_t k : moves) {
      const std::string h = Holding(path[k], path[k + 1]);
      wanted.push_back({path[k], h});
      wanted.push_back({path[k + 1], h});
    }
    Locate(wanted);
    const uint32_t main = ComponentOf(Node{}, "");
    for (size_t k : moves) {
      const Node& from = path[k];
      const Node& to = path[k + 1];
      const std::string h = Holding(from, to);
      const uint32_t a = ComponentOf(from, h), b = ComponentOf(to, h);
      if (a == 0 || b == 0 || a == b) continue;
      bool acted = false;
      if (h.empty() && main != 0) {
        // Every empty-handed move stays in the start's component.
        for (const Node* n : {&from, &to}) {
          if (ComponentOf(*n, "") == main) continue;
          const bool fixed = *n == path.front() || (pin && *n == *pin);
          if (!fixed && Exclude(*n)) acted = true;
        }
      }
      if (!acted && from.wp >= 0 && to.wp >= 0 && !IsForbidden(from, to)) {
        conn_forbidden_.push_back({from, to});
        acted = true;
      }
      *changed |= acted;
    }
  }
  bool IsForbidden(const Node& from, const Node& to) const {
    for (const auto* list : {&forbidden_, &conn_forbidden_})
      for (const Arc& a : *list)
        if (a.from == from && a.to == to) return true;
    return false;
  }
  bool HasConnectivityRules() const { return !excluded_.empty() || !conn_forbidden_.empty(); }
  // The roadmap's advice is dropped for the rest of the plan (it left no order).
  void DropConnectivityRules() {
    excluded_.clear();
    conn_forbidden_.clear();
    connectivity_off_ = true;
  }

  // ---- path planning ----
  std::shared_ptr<SegmentResult> Dispatch(const Node& from, const Node& to, Pool& pool) {
    const std::string key = Key(from) + ">" + Key(to);
    std::lock_guard<std::mutex> lock(mu_);
    auto& slot = cache_[key];
    if (slot) return slot;
    slot = std::make_shared<SegmentResult>();
    slot->from = from;
    slot->to = to;
    auto result = slot;
    pb::PlanSegmentRequest call;
    scene_.Fill(&call);
    auto* spec = call.mutable_segment();
    spec->set_index(dispatched_++);
    *spec->mutable_start() = Config(from);
    *spec->mutable_goal() = Config(to);
    if (to.kind == pb::SeqNode::PUTAWAY) spec->set_holding(types_[to.wp]);
    const auto& o = req_.options();
    call.mutable_options()->set_time_budget_ms(
        o.segment_budget_ms() > 0 ? o.segment_budget_ms() : options_.default_segment_budget_ms);
    call.mutable_options()->set_seed(o.seed());
    pool.Submit([this, result, call = std::move(call)] {
      SegmentAnswer a =
          PlanSegmentWithRetry(backends_, call, deadline_, options_.segment_retry_budget_factor);
      std::lock_guard<std::mutex> lock(mu_);
      if (a.planned()) {
        result->segment = std::move(a.segment);
      } else if (a.no_path()) {
        result->no_path = true;
        result->status = {StatusCode::kNotFound, a.detail, ""};
      } else {
        result->status = a.status;
      }
      result->done = true;
      cv_.notify_all();
    });
    return result;
  }

  // `hold` < 0: the dwell of the node the move leaves (a grasp's or a put-down's).
  void Emit(const Node& from, const Node& to, const pb::Segment& planned, uint32_t count,
            double hold_s = -1) {
    const bool put_back = from == to;
    pb::PlanEvent event;
    auto* out = event.mutable_segment();
    out->set_index(emitted_);
    out->set_count(count);
    out->set_from(Label(from));
    out->set_to(Label(to));
    if (to.kind == pb::SeqNode::PUTAWAY || put_back) out->set_holding(task_.workpieces(to.wp).id());
    pb::Segment* seg = out->mutable_segment();
    *seg = planned;
    seg->set_index(emitted_);
    // The dwell at a grasp or put-down is a hold at the start of the next move, so that t runs
    // on without gaps and motion_time_s covers it.
    const bool after_put_back = put_back_at_ && *put_back_at_ == from;
    const double hold = hold_s >= 0                         ? hold_s
                        : after_put_back                    ? 0.0  // held during the put-back
                        : from.kind == pb::SeqNode::GRASP   ? task_.grasp_dwell_s()
                        : from.kind == pb::SeqNode::PUTAWAY ? task_.putaway_dwell_s()
                                                            : 0.0;
    put_back_at_.reset();
    if (put_back) put_back_at_ = from;
    seg->clear_points();
    if (hold > 0 && planned.points_size() > 0) {
      auto* p = seg->add_points();
      p->set_t(t_);
      *p->mutable_q() = planned.points(0).q();
      p->mutable_qd()->Resize(planned.points(0).q_size(), 0.0);
      p->mutable_qdd()->Resize(planned.points(0).q_size(), 0.0);
    }
    double last = 0;
    for (const auto& p : planned.points()) {
      auto* q = seg->add_points();
      *q = p;
      q->set_t(t_ + hold + p.t());
      last = p.t();
    }
    seg->set_duration_s(hold + last);
    t_ += hold + last;
    if (to.kind == pb::SeqNode::PUTAWAY) {
      RecordPick(from, to);
      done_.insert(to.wp);
      holding_wp_ = -1;
    } else if (to.kind == pb::SeqNode::GRASP && !put_back) {
      holding_wp_ = to.wp;
    }
    if (emitted_ == 0) timing_.set_first_segment_ms(MsBetween(t_begin_, Clock::now()));
    ++emitted_;
    sink_(event);
  }

  // Re-chooses the order while its moves cross roadmap components (see
  // OrchestratorOptions::connectivity_rounds). If an order cannot be chosen any more, the last
  // one stands and the path planner decides.
  // `held` and `pin` as for Sequence; may run beside the streaming of the pinned first segment,
  // so it reads no streaming state (holding_wp_, emitted_, ...). Returns whether it changed `path`.
  // The rules a round adds are advice: when the order cannot be chosen with them, they are taken
  // back and the last order stands. `stop`, when raised, ends it after the current round.
  bool ChooseConnected(const Node& at, const std::vector<int>& remaining, uint32_t round,
                       std::vector<Node>* path, pb::PlanEvent* chosen, int held,
                       const Node* pin = nullptr, const std::atomic<bool>* stop = nullptr) {
    bool any = false;
    for (int c = 0; c < options_.connectivity_rounds && !connectivity_off_; ++c) {
      if ((stop && stop->load()) || Clock::now() >= deadline_) return any;
      const std::set<std::string> excluded_before = excluded_;
      const size_t forbidden_before = conn_forbidden_.size();
      auto take_back = [&] {
        excluded_ = excluded_before;
        conn_forbidden_.resize(forbidden_before);
      };
      bool changed = false;
      CheckConnectivity(*path, pin, &changed);
      if (!changed) return any;
      std::vector<Node> again;
      pb::PlanEvent event;
      if (!Sequence(at, remaining, round, &again, &event, held, pin).ok()) {
        take_back();
        return any;
      }
      if (held >= 0) {
        if (again.size() < 3 || !(again[1] == at)) {
          take_back();
          return any;
        }
        again.erase(again.begin() + 1);
      }
      *path = std::move(again);
      *chosen = std::move(event);
      ++connectivity_rounds_;
      any = true;
    }
    return any;
  }

  // Plan start: segment 0 (path[0] -> path[1]) goes to the path service alone, so it does not
  // share the path service's cores with the rest (time to first segment), and is streamed as soon
  // as it is planned; meanwhile ChooseConnected runs with path[1] pinned as the first pick. On
  // return `path` begins at `*at`: the pinned grasp if segment 0 was streamed, else the start.
  Status StreamFirstWhileChoosing(const std::vector<int>& remaining, uint32_t round,
                                  std::vector<Node>* path, Node* at, Pool& pool) {
    const Node pin = (*path)[1];
    auto first = Dispatch((*path)[0], pin, pool);
    std::vector<Node> settled = *path;
    pb::PlanEvent revised;
    bool changed = false;
    std::atomic<bool> stop{false};
    std::exception_ptr chooser_error;
    std::thread chooser([&] {
      try {
        changed = ChooseConnected((*path)[0], remaining, round, &settled, &revised, -1, &pin, &stop);
      } catch (...) {
        chooser_error = std::current_exception();
      }
    });
    // Joined on every way out, also when Emit throws (the stream's write failed).
    struct Join {
      std::thread& t;
      std::atomic<bool>& stop;
      ~Join() {
        stop = true;
        if (t.joinable()) t.join();
      }
    } join{chooser, stop};
    bool in_time;
    {
      std::unique_lock<std::mutex> lock(mu_);
      in_time = cv_.wait_until(lock, deadline_, [&] { return first->done; });
    }
    const uint32_t count = static_cast<uint32_t>(path->size() - 1);
    if (in_time && first->status.ok()) Emit((*path)[0], pin, first->segment, count);
    // A failed segment 0 makes the pinned order moot: no further rounds around it.
    if (!in_time || !first->status.ok()) stop = true;
    chooser.join();
    if (chooser_error) std::rethrow_exception(chooser_error);
    if (!in_time)
      return {StatusCode::kDeadlineExceeded, "the plan's deadline passed while planning segments", ""};
    if (settled.size() < 2 || !(settled[1] == pin))
      return {StatusCode::kInternal, "sequencing did not keep the committed first pick", ""};
    *path = std::move(settled);
    if (changed) sink_(revised);
    if (emitted_ == 1) {
      path->erase(path->begin());
      *at = pin;
    }
    return Status::Ok();
  }

  // Segments are streamed one by one, each as soon as it and all before it are planned, so the
  // robot can start on segment 0 while the rest are still being planned. The streamed prefix
  // therefore may end at a grasp with the workpiece in the gripper (holding_wp_ >= 0); a carry
  // move that then fails is recovered from there (see RecoverCarry).
  Status PlanPicks() {
    std::vector<int> remaining;
    for (int i = 0; i < task_.workpieces_size(); ++i)
      if (feasible_[i]) remaining.push_back(i);
    const auto& o = req_.options();
    const uint32_t max_rounds =
        o.max_resequence_rounds() > 0 ? o.max_resequence_rounds() : options_.default_resequence_rounds;
    Pool pool(options_.max_parallel_calls);
    Node at{};  // where the streamed prefix ends
    uint32_t round = 0;
    t_paths_begin_ = Clock::now();
    for (;;) {
      std::vector<Node> path;
      if (holding_wp_ >= 0) {
        bool any = false;
        Status s = RecoverCarry(at, pool, &any);
        if (!s.ok()) return s;
        if (!any) {
          const int k = holding_wp_;
          PutBack(at, "no collision-free path from " + Label(at) + " to any put-down of " +
                          task_.workpieces(k).id() + "; put back at its grasp pose");
          remaining.erase(std::remove(remaining.begin(), remaining.end(), k), remaining.end());
        }
      }
      if (remaining.empty()) {
        path = {at, Node{pb::SeqNode::END}};
      } else {
        pb::PlanEvent chosen;
        Status s = Sequence(at, remaining, round, &path, &chosen, holding_wp_);
        if (!s.ok() && !IsFatal(s, deadline_) && HasConnectivityRules()) {
          // The roadmap's advice may be what leaves no order: plan without it from here on.
          DropConnectivityRules();
          s = Sequence(at, remaining, round, &path, &chosen, holding_wp_);
        }
        if (!s.ok()) {
          if (IsFatal(s, deadline_) || s.code == StatusCode::kInternal) return s;
          if (holding_wp_ >= 0) {
            // No order lets the held workpiece be put down: it goes back where it was picked.
            const int k = holding_wp_;
            PutBack(at, "no put-down of " + task_.workpieces(k).id() + " has a path (" +
                            s.message + "); put back at its grasp pose");
            remaining.erase(std::remove(remaining.begin(), remaining.end(), k), remaining.end());
            continue;
          }
          if (round == 0) return s;
          // The forbidden moves left no order: give up on the rest, but still reach the end.
          for (int i : remaining) Drop(i, "no order avoids the moves the path planner failed on (" + s.message + ")");
          remaining.clear();
          continue;
        }
        if (holding_wp_ >= 0) {
          // The held workpiece comes first with the grasp it is held by: drop the zero move.
          if (path.size() < 3 || !(path[1] == at))
            return {StatusCode::kInternal, "sequencing did not start with the held workpiece", ""};
          path.erase(path.begin() + 1);
        }
        sink_(chosen);
        if (emitted_ == 0 && options_.first_segment_alone && path.size() > 2) {
          // The first pick is committed now: segment 0 is planned and streamed while the rest
          // of the order is checked against the roadmap and chosen again (with that pick first).
          Status f = StreamFirstWhileChoosing(remaining, round, &path, &at, pool);
          if (!f.ok()) return f;
        } else if (ChooseConnected(at, remaining, round, &path, &chosen, holding_wp_)) {
          sink_(chosen);
        }
      }
      // Everything not yet streamed at once, in execution order.
      std::vector<std::shared_ptr<SegmentResult>> results;
      for (size_t k = 0; k + 1 < path.size(); ++k) {
        results.push_back(Dispatch(path[k], path[k + 1], pool));
        // Behind a first move already known to have no path, the rest would be planned for nothing.
        std::lock_guard<std::mutex> lock(mu_);
        if (k == 0 && results[0]->done && !results[0]->status.ok()) break;
      }
      const size_t segs = results.size();
      const uint32_t count = static_cast<uint32_t>(emitted_ + segs);
      size_t next = 0;
      Status failure;
      bool failed = false, failure_fatal = false;
      while (next < segs) {
        std::unique_lock<std::mutex> lock(mu_);
        bool in_time = cv_.wait_until(lock, deadline_, [&] { return results[next]->done; });
        if (!in_time)
          return {StatusCode::kDeadlineExceeded, "the plan's deadline passed while planning segments", ""};
        if (!results[next]->status.ok()) {
          failure = results[next]->status;
          failure_fatal = IsFatal(*results[next], deadline_);
          failed = true;
          break;
        }
        // Everything already planned in a row goes out together.
        size_t until = next + 1;
        while (until < segs && results[until]->done && results[until]->status.ok()) ++until;
        lock.unlock();
        for (size_t k = next; k < until; ++k) Emit(path[k], path[k + 1], results[k]->segment, count);
        next = until;
        at = path[next];
      }
      if (!failed) break;  // all streamed
      if (failure_fatal) {
        failure.message = "path: " + failure.message;
        return failure;
      }
      const Node from = path[next];
      const Node to = path[next + 1];
      const std::string why = "no collision-free path " + Label(from) + " -> " + Label(to) + " (" +
                              failure.message + ")";
      // What is not yet put down is re-sequenced from `at` (incl. a held workpiece).
      std::vector<int> rest;
      for (int i : remaining)
        if (!done_.count(i) && !dropped_.count(i)) rest.push_back(i);
      if (from.kind == pb::SeqNode::START && to.kind == pb::SeqNode::END)
        return {StatusCode::kAborted, why, ""};
      if (rest.empty() && to.kind == pb::SeqNode::END)
        return {StatusCode::kAborted, why, ""};
      ForbidKnownFailures();
      ++round;
      if (round > max_rounds) {
        // Out of rounds: the workpiece this move serves is left out, so each further failure
        // still shrinks the problem. A held one is always recovered (one round, bounded by
        // its put-down candidates) or put back, never left in the gripper.
        const int victim = to.kind == pb::SeqNode::END ? from.wp : to.wp;
        if (victim != holding_wp_) {
          Drop(victim, why);
          rest.erase(std::remove(rest.begin(), rest.end(), victim), rest.end());
        }
      }
      remaining = rest;
      resequence_rounds_ = round;
    }
    timing_.set_path_planning_ms(MsBetween(t_paths_begin_, Clock::now()));
    return Status::Ok();
  }

  // Every move known to have no path is forbidden, not only the last one: segments of the old
  // order that failed meanwhile would otherwise cost a round each.
  void ForbidKnownFailures() {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& [key, r] : cache_) {
      if (!r->done || r->status.ok() || IsFatal(*r, deadline_)) continue;
      Forbid(r->from, r->to);
    }
  }
  void Forbid(const Node& from, const Node& to) {
    for (const Arc& a : forbidden_)
      if (a.from == from && a.to == to) return;
    forbidden_.push_back({from, to});
  }

  // The robot holds workpiece k at grasp `at` and its carry move failed. Every put-down of k is
  // tried from there at once; as soon as one has a path (or all have answered), the ones without
  // a known path are forbidden, so the re-sequencing that follows can only choose a carry move
  // that is already planned: recovery costs one round, not one per put-down candidate.
  Status RecoverCarry(const Node& at, Pool& pool, bool* any_path) {
    const int k = holding_wp_;
    std::vector<std::shared_ptr<SegmentResult>> tries;
    for (uint32_t p = 0; p < static_cast<uint32_t>(solutions_[k].putaway_size()); ++p)
      tries.push_back(Dispatch(at, Node{pb::SeqNode::PUTAWAY, k, p}, pool));
    std::unique_lock<std::mutex> lock(mu_);
    bool in_time = cv_.wait_until(lock, deadline_, [&] {
      bool all = true;
      for (const auto& r : tries) {
        if (r->done && r->status.ok()) return true;
        all &= r->done;
      }
      return all;
    });
    if (!in_time)
      return {StatusCode::kDeadlineExceeded, "the plan's deadline passed while planning segments", ""};
    bool any = false;
    Status fatal;
    for (const auto& r : tries) {
      if (r->done && r->status.ok()) any = true;
      else if (r->done && IsFatal(*r, deadline_)) fatal = r->status;
    }
    if (!any && !fatal.ok()) {
      fatal.message = "path: " + fatal.message;
      return fatal;
    }
    for (const auto& r : tries)
      if (!(r->done && r->status.ok())) Forbid(r->from, r->to);
    *any_path = any;
    return Status::Ok();
  }

  // The held workpiece goes back where it was picked: a move that stays at the grasp
  // configuration (its put-down pose is its grasp pose, always reachable and collision-free),
  // held for the grasp and release dwell. The workpiece is reported unreachable with `why`.
  void PutBack(const Node& at, const std::string& why) {
    const int k = holding_wp_;
    pb::Segment planned;
    planned.set_planner("put-back");
    const double hold = task_.grasp_dwell_s() + task_.putaway_dwell_s();
    for (double t : {0.0, std::max(hold, kMinPutBackS)}) {
      auto* p = planned.add_points();
      p->set_t(t);
      *p->mutable_q() = Config(at).q();
      p->mutable_qd()->Resize(Config(at).q_size(), 0.0);
      p->mutable_qdd()->Resize(Config(at).q_size(), 0.0);
    }
    Emit(at, at, planned, emitted_ + 1, /*hold=*/0.0);
    holding_wp_ = -1;
    Drop(k, why);
  }

  // Straight joint-space time of the executed sequence plus dwell: the sequencing objective.
  double SequenceTime() const {
    double t = 0;
    kinematics::Joints prev = start_;
    auto move = [&](const pb::JointConfig& c) {
      kinematics::Joints q;
      for (int j = 0; j < kinematics::kDof; ++j) q[j] = c.q(j);
      t += motion::MoveTime(std::span<const double>(prev.data(), kinematics::kDof),
                            std::span<const double>(q.data(), kinematics::kDof),
                            std::span<const double>(robot_.v_max.data(), kinematics::kDof),
                            std::span<const double>(robot_.a_max.data(), kinematics::kDof));
      prev = q;
    };
    for (const auto& p : picks_) {
      move(p.grasp_config());
      t += task_.grasp_dwell_s();
      move(p.putaway_config());
      t += task_.putaway_dwell_s();
    }
    move(task_.end());
    return t;
  }

  void RecordPick(const Node& grasp, const Node& putaway) {
    pb::PlanPick pick;
    const auto& w = task_.workpieces(grasp.wp);
    pick.set_workpiece(w.id());
    auto pose = [&](const pb::IkCandidate& c, const auto& poses, pb::Pose* out) {
      const uint32_t sym = std::max<uint32_t>(1, w.symmetry());
      const int idx = std::min<int>(c.pose_index(), poses.size() - 1);
      Eigen::Matrix4d m = posemath::FromProto(poses[idx]) *
                          posemath::RotZ(2 * M_PI * (c.symmetry_step() % sym) / sym);
      posemath::ToProto(m, out);
    };
    const auto& gc = solutions_[grasp.wp].grasp(grasp.cand);
    const auto& pc = solutions_[putaway.wp].putaway(putaway.cand);
    pose(gc, w.grasp_poses(), pick.mutable_grasp_pose());
    pose(pc, w.putaway_poses(), pick.mutable_putaway_pose());
    *pick.mutable_grasp_config() = gc.config();
    *pick.mutable_putaway_config() = pc.config();
    picks_.push_back(std::move(pick));
  }

  void EmitSummary() {
    pb::PlanEvent event;
    auto* s = event.mutable_summary();
    s->set_status(unreachable_.empty() ? pb::PLAN_OK : pb::PLAN_PARTIAL);
    for (const auto& p : picks_) s->add_order(p.workpiece());
    s->set_motion_time_s(t_);
    s->set_sequence_motion_time_s(SequenceTime());
    *s->mutable_unreachable() = unreachable_;
    timing_.set_sequencing_ms(sequencing_ms_);
    timing_.set_total_ms(MsBetween(t_begin_, Clock::now()));
    *s->mutable_timing() = timing_;
    s->set_solver(solver_);
    s->set_proven_optimal(proven_optimal_);
    s->set_resequence_rounds(resequence_rounds_);
    s->set_connectivity_rounds(connectivity_rounds_);
    for (const auto& p : picks_) *s->add_picks() = p;
    sink_(event);
  }

  const PlanScene& scene_;
  const pb::PlanRequest& req_;
  const pb::Task& task_;
  const Clock::time_point deadline_;
  Backends& backends_;
  const EventSink& sink_;
  const OrchestratorOptions& options_;
  const Clock::time_point t_begin_;
  Clock::time_point t_paths_begin_;

  kinematics::RobotModel robot_;
  kinematics::Joints start_, end_;
  std::map<std::string, int> index_;
  std::vector<std::string> types_;
  std::vector<pb::WorkpieceSolution> solutions_;
  std::vector<bool> feasible_;
  std::set<int> dropped_;
  std::set<int> done_;        // put down (streamed)
  int holding_wp_ = -1;       // the workpiece in the gripper at the end of the streamed prefix
  std::optional<Node> put_back_at_;  // the last streamed segment was a put-back there
  google::protobuf::RepeatedPtrField<pb::Unreachable> unreachable_;
  std::vector<Arc> forbidden_;
  // The roadmap's advice (CheckConnectivity), kept apart from the path planner's verdicts.
  std::set<std::string> excluded_;           // candidate keys left out of orders
  std::vector<Arc> conn_forbidden_;          // moves between components
  bool connectivity_off_ = false;            // advice dropped (DropConnectivityRules)
  std::map<std::string, uint32_t> located_;  // LocKey -> trusted component (0: unknown)
  std::map<std::string, uint64_t> roadmap_of_;  // holding -> fingerprint of the labels' roadmap
  uint32_t connectivity_rounds_ = 0;
  std::vector<pb::PlanPick> picks_;
  pb::Timing timing_;
  double sequencing_ms_ = 0;
  std::string solver_;
  bool proven_optimal_ = false;
  uint32_t resequence_rounds_ = 0;

  std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::string, std::shared_ptr<SegmentResult>> cache_;  // guarded by mu_
  uint32_t dispatched_ = 0;                                      // guarded by mu_
  uint32_t emitted_ = 0;
  double t_ = 0;  // trajectory time so far
};

}  // namespace

Status RunPlan(const pb::PlanRequest& request, Clock::time_point deadline, Backends& backends,
               const EventSink& sink, const OrchestratorOptions& options,
               const std::atomic<bool>* cancel) {
  try {
    // Once cancelled, every call in flight or still to come ends with CANCELLED, which ends the
    // plan like any other service error.
    const std::unique_ptr<Backends> cancellable = cancel ? backends.WithCancel(cancel) : nullptr;
    Backends& calls = cancellable ? *cancellable : backends;
    const PlanScene scene(calls, request, options.scenes);
    PlanRun run(request, deadline, calls, sink, options, scene);
    Status s = run.Run();
    if (!s.ok() && cancel && cancel->load())
      return {StatusCode::kCancelled, "the plan was cancelled (" + s.message + ")", s.field};
    return s;
  } catch (const StatusError& e) {
    return e.status();
  } catch (const std::exception& e) {
    return {StatusCode::kInternal, std::string("gateway: ") + e.what(), ""};
  }
}

}  // namespace cellplan::gateway
