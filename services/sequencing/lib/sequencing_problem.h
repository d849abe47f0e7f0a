#pragma once
// The workpiece sequencing problem: from the start configuration, for each workpiece one grasp
// configuration then one put-down configuration, in some order, to the end configuration;
// minimise the total motion time (common/motion MoveTime per move, plus dwell per grasp and per
// put-down). Optional precedence ("a before b") and forbidden moves.
#include <string>
#include <utility>
#include <vector>

namespace cellplan::sequencing {

// Size caps of one sequencing request (documented in proto/cellplan/v1/sequencing.proto and
// services/sequencing/README.md). The cost matrix is (put-down candidates)^2; these keep it and
// the time to fill it bounded: at the cap about 420 MiB (cost matrices and the solver's graph;
// the gateway sends at most 200 workpieces x 16 candidates = 3200) and about a second.
inline constexpr size_t kMaxSeqWorkpieces = 1000;
inline constexpr size_t kMaxSeqCandidatesPerSide = 1024;  // grasp or put-down configs per workpiece
inline constexpr size_t kMaxSeqPutawayNodes = 4000;       // put-down candidates in all: matrix side
inline constexpr size_t kMaxSeqGraspNodes = 40000;        // grasp candidates in all
inline constexpr size_t kMaxSeqJoints = 32;
inline constexpr size_t kMaxSeqPrecedence = 100000;
inline constexpr size_t kMaxSeqForbidden = 100000;
inline constexpr size_t kMaxSeqAfterPerGrasp = 64;     // grasp_after ids per grasp candidate
inline constexpr size_t kMaxSeqAfterSetsPerWorkpiece = 16;  // distinct grasp_after lists per workpiece

using Config = std::vector<double>;  // joint angles, rad

struct SeqWorkpiece {
  std::string id;
  std::vector<Config> grasp;    // candidate grasp configurations
  std::vector<Config> putaway;  // candidate put-down configurations
  // Approach and retreat (issue #15), one per candidate or empty: a free move arrives at a
  // candidate's entry and leaves from its exit (empty: the configuration itself), and choosing the
  // candidate costs its fixed time (the linear moves between them; empty: 0) besides its moves.
  std::vector<Config> grasp_entry, grasp_exit, putaway_entry, putaway_exit;
  std::vector<double> grasp_fixed_s, putaway_fixed_s;
  // Node precedence (issue #15), one list per grasp candidate or empty: grasp a is usable only
  // once every workpiece in grasp_after[a] has been picked (its neighbours that block the open
  // fingers or the approach line).
  std::vector<std::vector<std::string>> grasp_after;

  const Config& GraspEntry(size_t a) const { return grasp_entry.empty() ? grasp[a] : grasp_entry[a]; }
  const Config& GraspExit(size_t a) const { return grasp_exit.empty() ? grasp[a] : grasp_exit[a]; }
  const Config& PutEntry(size_t b) const { return putaway_entry.empty() ? putaway[b] : putaway_entry[b]; }
  const Config& PutExit(size_t b) const { return putaway_exit.empty() ? putaway[b] : putaway_exit[b]; }
  double GraspFixed(size_t a) const { return grasp_fixed_s.empty() ? 0.0 : grasp_fixed_s[a]; }
  double PutFixed(size_t b) const { return putaway_fixed_s.empty() ? 0.0 : putaway_fixed_s[b]; }
};

// A node of the sequencing graph, as the gateway names it when it forbids a move.
struct SeqNodeRef {
  enum class Kind { kStart, kGrasp, kPutaway, kEnd };
  Kind kind = Kind::kStart;
  std::string workpiece;  // kGrasp / kPutaway
  int candidate = 0;      // index into grasp / putaway
};

struct SeqForbiddenArc {
  SeqNodeRef from, to;
};

// A free move (exit of `from` to entry of `to`) whose time the caller knows better than MoveTime: the planned duration of a detour
// around an obstacle, or the path service's estimate of one (path-aware sequencing). Replaces
// MoveTime for that move in the cost matrix and in the reported motion time.
struct SeqArcCost {
  SeqNodeRef from, to;
  double time_s = 0;
};

struct SequencingProblem {
  Config start, end;
  std::vector<double> v_max, a_max;  // rad/s, rad/s^2, per joint
  double grasp_dwell_s = 0;
  double putaway_dwell_s = 0;
  std::vector<SeqWorkpiece> workpieces;
  std::vector<std::pair<std::string, std::string>> precedence;  // (before, after) workpiece ids
  std::vector<SeqForbiddenArc> forbidden;
  std::vector<SeqArcCost> arc_costs;
};

// Throws StatusError(RESOURCE_EXHAUSTED) naming the field and the cap when a size cap above is
// exceeded (checked first, before any per-element work); otherwise StatusError(INVALID_ARGUMENT)
// naming the field: empty or mismatched joint counts, NaN or
// infinite values, non-positive limits, negative dwell, empty or duplicate ids, a workpiece with
// no candidates ("workpieces[2].grasp: no candidate configuration"), unknown precedence ids,
// precedence cycles (named by id), forbidden arcs or arc costs that name unknown nodes or are not
// moves, arc costs that are negative or not finite, grasp_after of the wrong size or naming an
// unknown id or the workpiece itself. The solver's graph has (put-down candidates) x (distinct
// grasp_after lists) nodes per workpiece; their sum is capped like the put-down candidates.
void ValidateSequencingProblem(const SequencingProblem& problem);

}  // namespace cellplan::sequencing
