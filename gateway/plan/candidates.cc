#include "gateway/plan/candidates.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "common/motion/motion_time.h"

namespace cellplan::gateway::plan {

namespace pb = cellplan::v1;
using Candidates = google::protobuf::RepeatedPtrField<pb::IkCandidate>;

double TimeFromStart(const pb::JointConfig& c, const kinematics::Joints& start,
                     const kinematics::RobotModel& robot) {
  kinematics::Joints q;
  for (int j = 0; j < kinematics::kDof; ++j) q[j] = c.q_size() > j ? c.q(j) : 0.0;
  return motion::MoveTime(start, q, robot.v_max, robot.a_max);
}

bool SameTurnAsStart(const pb::JointConfig& c, const kinematics::Joints& start) {
  for (int j = 1; j <= 4; ++j) {
    const double q = c.q_size() > j ? c.q(j) : 0.0;
    const double d = std::abs(q - start[j]);
    if (d > M_PI + 1e-9) return false;
    if (d > M_PI - 1e-9 && !(q > -M_PI && q <= M_PI + 1e-12)) return false;
  }
  return true;
}

void PruneCandidates(Candidates* cands, const kinematics::Joints& start,
                     const kinematics::RobotModel& robot, const CandidateLimits& limits) {
  if (limits.same_turn_as_start) {
    Candidates kept;
    for (const auto& c : *cands)
      if (SameTurnAsStart(c.config(), start)) *kept.Add() = c;
    if (!kept.empty()) cands->Swap(&kept);
  }
  const int limit = limits.max_candidates;
  if (limit <= 0 || cands->size() <= limit) return;
  // A grasp blocked by a tray neighbour (issue #15) ranks after every free one: pruning must not
  // drop the only grasps usable before the neighbour is picked.
  std::vector<std::tuple<bool, double, int>> scored;
  for (int k = 0; k < cands->size(); ++k)
    scored.push_back({(*cands)[k].blocked_by_size() > 0, TimeFromStart((*cands)[k].config(), start, robot), k});
  std::stable_sort(scored.begin(), scored.end());
  std::vector<int> keep;
  std::set<uint32_t> branches;
  for (const auto& [blocked, t, k] : scored)  // the best of each branch first
    if (static_cast<int>(keep.size()) < limit && branches.insert((*cands)[k].branch()).second)
      keep.push_back(k);
  for (const auto& [blocked, t, k] : scored)
    if (static_cast<int>(keep.size()) < limit && std::find(keep.begin(), keep.end(), k) == keep.end())
      keep.push_back(k);
  std::sort(keep.begin(), keep.end());
  Candidates kept;
  for (int k : keep) *kept.Add() = (*cands)[k];
  cands->Swap(&kept);
}

}  // namespace cellplan::gateway::plan
