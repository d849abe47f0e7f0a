#include "services/sequencing/lib/sequencing_problem.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "common/status/status.h"
#include "services/sequencing/lib/precedence_graph.h"

namespace cellplan::sequencing {
namespace {

std::string Idx(const std::string& base, size_t i) { return base + "[" + std::to_string(i) + "]"; }

void CheckConfig(const Config& q, size_t dof, const std::string& field) {
  if (q.size() != dof) {
    ThrowInvalidArgument(field, "has " + std::to_string(q.size()) + " joints, expected " +
                                    std::to_string(dof) + " (as start)");
  }
  for (size_t j = 0; j < q.size(); ++j) {
    if (!std::isfinite(q[j])) ThrowInvalidArgument(Idx(field, j), std::isnan(q[j]) ? "is NaN" : "is infinite");
  }
}

void CheckLimits(const std::vector<double>& v, size_t dof, const std::string& field) {
  if (v.size() != dof) {
    ThrowInvalidArgument(field, "has " + std::to_string(v.size()) + " entries, expected " +
                                    std::to_string(dof) + " (one per joint)");
  }
  for (size_t j = 0; j < v.size(); ++j) {
    if (std::isnan(v[j])) ThrowInvalidArgument(Idx(field, j), "is NaN");
    if (!(v[j] > 0) || !std::isfinite(v[j])) {
      ThrowInvalidArgument(Idx(field, j), "must be positive and finite, got " + std::to_string(v[j]));
    }
  }
}

void CheckDwell(double d, const std::string& field) {
  if (!std::isfinite(d) || d < 0) ThrowInvalidArgument(field, "must be a finite value >= 0");
}

const char* KindName(SeqNodeRef::Kind k) {
  switch (k) {
    case SeqNodeRef::Kind::kStart: return "START";
    case SeqNodeRef::Kind::kGrasp: return "GRASP";
    case SeqNodeRef::Kind::kPutaway: return "PUTAWAY";
    case SeqNodeRef::Kind::kEnd: return "END";
  }
  return "?";
}

[[noreturn]] void ThrowOverCap(const std::string& field, size_t count, const char* what, size_t cap) {
  throw StatusError(Status{StatusCode::kResourceExhausted,
                           std::to_string(count) + " " + what + "; at most " + std::to_string(cap) +
                               " per request",
                           field});
}

void CheckCaps(const SequencingProblem& p) {
  if (p.start.size() > kMaxSeqJoints) ThrowOverCap("start", p.start.size(), "joints", kMaxSeqJoints);
  if (p.workpieces.size() > kMaxSeqWorkpieces)
    ThrowOverCap("workpieces", p.workpieces.size(), "workpieces", kMaxSeqWorkpieces);
  if (p.precedence.size() > kMaxSeqPrecedence)
    ThrowOverCap("precedence", p.precedence.size(), "precedence pairs", kMaxSeqPrecedence);
  if (p.forbidden.size() > kMaxSeqForbidden)
    ThrowOverCap("forbidden", p.forbidden.size(), "forbidden arcs", kMaxSeqForbidden);
  size_t puts = 0, grasps = 0, nodes = 0;
  for (size_t i = 0; i < p.workpieces.size(); ++i) {
    const SeqWorkpiece& w = p.workpieces[i];
    std::vector<std::vector<std::string>> sets;
    for (size_t a = 0; a < w.grasp_after.size(); ++a) {
      if (w.grasp_after[a].size() > kMaxSeqAfterPerGrasp)
        ThrowOverCap(Idx(Idx("workpieces", i) + ".grasp_after", a), w.grasp_after[a].size(), "ids",
                     kMaxSeqAfterPerGrasp);
      std::vector<std::string> set = w.grasp_after[a];
      std::sort(set.begin(), set.end());
      set.erase(std::unique(set.begin(), set.end()), set.end());
      if (std::find(sets.begin(), sets.end(), set) == sets.end()) sets.push_back(std::move(set));
    }
    if (sets.size() > kMaxSeqAfterSetsPerWorkpiece)
      ThrowOverCap(Idx("workpieces", i) + ".grasp_after", sets.size(), "distinct lists",
                   kMaxSeqAfterSetsPerWorkpiece);
    nodes += w.putaway.size() * std::max<size_t>(1, sets.size());
    if (w.grasp.size() > kMaxSeqCandidatesPerSide)
      ThrowOverCap(Idx("workpieces", i) + ".grasp", w.grasp.size(), "grasp candidates", kMaxSeqCandidatesPerSide);
    if (w.putaway.size() > kMaxSeqCandidatesPerSide)
      ThrowOverCap(Idx("workpieces", i) + ".putaway", w.putaway.size(), "put-down candidates",
                   kMaxSeqCandidatesPerSide);
    puts += w.putaway.size();
    grasps += w.grasp.size();
  }
  if (puts > kMaxSeqPutawayNodes)
    ThrowOverCap("workpieces", puts, "put-down candidates in all (the cost matrix's side)", kMaxSeqPutawayNodes);
  if (nodes > kMaxSeqPutawayNodes)
    ThrowOverCap("workpieces", nodes,
                 "solver nodes in all (put-down candidates x distinct grasp_after lists)", kMaxSeqPutawayNodes);
  if (grasps > kMaxSeqGraspNodes) ThrowOverCap("workpieces", grasps, "grasp candidates in all", kMaxSeqGraspNodes);
}

}  // namespace

void ValidateSequencingProblem(const SequencingProblem& p) {
  CheckCaps(p);
  if (p.start.empty()) ThrowInvalidArgument("start", "no joint values");
  const size_t dof = p.start.size();
  CheckConfig(p.start, dof, "start");
  CheckConfig(p.end, dof, "end");
  CheckLimits(p.v_max, dof, "v_max");
  CheckLimits(p.a_max, dof, "a_max");
  CheckDwell(p.grasp_dwell_s, "grasp_dwell_s");
  CheckDwell(p.putaway_dwell_s, "putaway_dwell_s");
  std::unordered_map<std::string, size_t> index;
  for (size_t i = 0; i < p.workpieces.size(); ++i) {
    const SeqWorkpiece& w = p.workpieces[i];
    const std::string field = Idx("workpieces", i);
    if (w.id.empty()) ThrowInvalidArgument(field + ".id", "is empty");
    if (auto [it, fresh] = index.emplace(w.id, i); !fresh) {
      ThrowInvalidArgument(field + ".id", "duplicate id \"" + w.id + "\" (also workpieces[" +
                                              std::to_string(it->second) + "])");
    }
    if (w.grasp.empty()) ThrowInvalidArgument(field + ".grasp", "no candidate configuration");
    if (w.putaway.empty()) ThrowInvalidArgument(field + ".putaway", "no candidate configuration");
    for (size_t k = 0; k < w.grasp.size(); ++k) CheckConfig(w.grasp[k], dof, Idx(field + ".grasp", k));
    for (size_t k = 0; k < w.putaway.size(); ++k) CheckConfig(w.putaway[k], dof, Idx(field + ".putaway", k));
    const auto check_list = [&](const std::vector<Config>& list, size_t n, const std::string& f) {
      if (!list.empty() && list.size() != n)
        ThrowInvalidArgument(f, "needs one entry per candidate (" + std::to_string(n) + ") or none");
      for (size_t k = 0; k < list.size(); ++k) CheckConfig(list[k], dof, Idx(f, k));
    };
    const auto check_fixed = [&](const std::vector<double>& list, size_t n, const std::string& f) {
      if (!list.empty() && list.size() != n)
        ThrowInvalidArgument(f, "needs one entry per candidate (" + std::to_string(n) + ") or none");
      for (size_t k = 0; k < list.size(); ++k)
        if (!std::isfinite(list[k]) || list[k] < 0)
          ThrowInvalidArgument(Idx(f, k), "must be a finite time >= 0");
    };
    check_list(w.grasp_entry, w.grasp.size(), field + ".grasp_entry");
    check_list(w.grasp_exit, w.grasp.size(), field + ".grasp_exit");
    check_list(w.putaway_entry, w.putaway.size(), field + ".putaway_entry");
    check_list(w.putaway_exit, w.putaway.size(), field + ".putaway_exit");
    check_fixed(w.grasp_fixed_s, w.grasp.size(), field + ".grasp_fixed_s");
    check_fixed(w.putaway_fixed_s, w.putaway.size(), field + ".putaway_fixed_s");
  }
  for (size_t i = 0; i < p.workpieces.size(); ++i) {
    const SeqWorkpiece& w = p.workpieces[i];
    const std::string field = Idx("workpieces", i) + ".grasp_after";
    if (!w.grasp_after.empty() && w.grasp_after.size() != w.grasp.size())
      ThrowInvalidArgument(field, "needs one entry per grasp candidate (" + std::to_string(w.grasp.size()) + ") or none");
    for (size_t a = 0; a < w.grasp_after.size(); ++a) {
      for (size_t k = 0; k < w.grasp_after[a].size(); ++k) {
        const std::string& id = w.grasp_after[a][k];
        const std::string f = Idx(Idx(field, a), k);
        if (index.find(id) == index.end()) ThrowInvalidArgument(f, "unknown workpiece id \"" + id + "\"");
        if (id == w.id) ThrowInvalidArgument(f, "names the workpiece itself");
      }
    }
  }
  std::vector<std::pair<int, int>> pairs;
  for (size_t i = 0; i < p.precedence.size(); ++i) {
    const auto& [a, b] = p.precedence[i];
    const std::string field = Idx("precedence", i);
    auto ia = index.find(a);
    if (ia == index.end()) ThrowInvalidArgument(field + ".before", "unknown workpiece id \"" + a + "\"");
    auto ib = index.find(b);
    if (ib == index.end()) ThrowInvalidArgument(field + ".after", "unknown workpiece id \"" + b + "\"");
    pairs.emplace_back(static_cast<int>(ia->second), static_cast<int>(ib->second));
  }
  const std::vector<int> cycle = FindPrecedenceCycle(static_cast<int>(p.workpieces.size()), pairs);
  if (!cycle.empty()) {
    std::string text;
    for (int c : cycle) text += p.workpieces[c].id + " -> ";
    ThrowInvalidArgument("precedence", "cycle " + text + p.workpieces[cycle.front()].id);
  }
  auto check_arc = [&](const SeqNodeRef& from, const SeqNodeRef& to, const std::string& field) {
    int wp[2] = {-1, -1};
    const SeqNodeRef* ends[2] = {&from, &to};
    const char* names[2] = {".from", ".to"};
    for (int e = 0; e < 2; ++e) {
      const SeqNodeRef& n = *ends[e];
      if (n.kind != SeqNodeRef::Kind::kGrasp && n.kind != SeqNodeRef::Kind::kPutaway) continue;
      auto it = index.find(n.workpiece);
      if (it == index.end()) {
        ThrowInvalidArgument(field + names[e] + ".workpiece", "unknown workpiece id \"" + n.workpiece + "\"");
      }
      wp[e] = static_cast<int>(it->second);
      const SeqWorkpiece& w = p.workpieces[wp[e]];
      const size_t count = n.kind == SeqNodeRef::Kind::kGrasp ? w.grasp.size() : w.putaway.size();
      if (n.candidate < 0 || static_cast<size_t>(n.candidate) >= count) {
        ThrowInvalidArgument(field + names[e] + ".candidate",
                             "index " + std::to_string(n.candidate) + " out of range (" +
                                 std::to_string(count) + " candidates)");
      }
    }
    using K = SeqNodeRef::Kind;
    const K f = from.kind, t = to.kind;
    const bool is_move = (f == K::kStart && (t == K::kGrasp || t == K::kEnd)) ||
                         (f == K::kGrasp && t == K::kPutaway && wp[0] == wp[1]) ||
                         (f == K::kPutaway && t == K::kGrasp && wp[0] != wp[1]) ||
                         (f == K::kPutaway && t == K::kEnd);
    if (!is_move) {
      ThrowInvalidArgument(field, std::string("not a move of the sequencing graph (") +
                                      KindName(f) + " -> " + KindName(t) + ")");
    }
  };
  for (size_t i = 0; i < p.forbidden.size(); ++i) {
    check_arc(p.forbidden[i].from, p.forbidden[i].to, Idx("forbidden", i));
  }
  for (size_t i = 0; i < p.arc_costs.size(); ++i) {
    const SeqArcCost& c = p.arc_costs[i];
    check_arc(c.from, c.to, Idx("arc_costs", i));
    if (!std::isfinite(c.time_s) || c.time_s < 0) {
      ThrowInvalidArgument(Idx("arc_costs", i) + ".time_s", "must be finite and >= 0");
    }
  }
}

}  // namespace cellplan::sequencing
