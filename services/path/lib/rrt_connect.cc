#include "services/path/lib/rrt_connect.h"

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <atomic>
#include <mutex>

#include "services/path/lib/ompl_joint_space.h"

namespace cellplan::path {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

void QuietOmpl() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_ERROR); });
}

}  // namespace

RrtResult PlanRrtConnect(const PlanningSpace& space, const Joints& start, const Joints& goal,
                         std::chrono::steady_clock::time_point deadline, const RrtOptions& options) {
  QuietOmpl();
  RrtResult result;
  auto state_space = JointStateSpace(space);
  // Distinct, reproducible seeds per sampler the planner allocates (it allocates one per tree use).
  auto counter = std::make_shared<std::atomic<uint32_t>>(0);
  const uint64_t seed = options.seed;
  state_space->setStateSamplerAllocator([seed, counter](const ob::StateSpace* s) {
    const uint32_t k = counter->fetch_add(1);
    const uint32_t local = static_cast<uint32_t>((seed * 0x9E3779B97F4A7C15ull + k) >> 16) | 1u;
    return std::make_shared<SeededSampler>(s, local);
  });

  og::SimpleSetup ss(state_space);
  ss.setStateValidityChecker([&space](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    Joints q;
    for (int j = 0; j < kDof; ++j) q[j] = v->values[j];
    return space.IsValid(q);
  });
  if (options.motion_resolution > 0) {
    ss.getSpaceInformation()->setStateValidityCheckingResolution(
        options.motion_resolution / state_space->getMaximumExtent());
  }
  auto planner = std::make_shared<og::RRTConnect>(ss.getSpaceInformation());
  if (options.range > 0) planner->setRange(options.range);
  ss.setPlanner(planner);
  ob::ScopedState<> s(state_space), g(state_space);
  for (int j = 0; j < kDof; ++j) {
    s[j] = start[j];
    g[j] = goal[j];
  }
  ss.setStartAndGoalStates(s, g);
  const double seconds =
      std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
  if (seconds <= 0) return result;
  const std::atomic<bool>* cancel = options.cancel;
  const ob::PlannerStatus st =
      cancel ? ss.solve(ob::plannerOrTerminationCondition(
                   ob::timedPlannerTerminationCondition(seconds),
                   ob::PlannerTerminationCondition([cancel] { return cancel->load(); })))
             : ss.solve(seconds);
  if (st != ob::PlannerStatus::EXACT_SOLUTION || !ss.haveExactSolutionPath()) return result;
  const og::PathGeometric& p = ss.getSolutionPath();
  for (size_t i = 0; i < p.getStateCount(); ++i) {
    const auto* v = p.getState(i)->as<ob::RealVectorStateSpace::StateType>();
    Joints q;
    for (int j = 0; j < kDof; ++j) q[j] = v->values[j];
    result.path.push_back(q);
  }
  // Exact ends: OMPL copies the states, but make the contract explicit.
  result.path.front() = start;
  result.path.back() = goal;
  result.status = RrtStatus::kFound;
  return result;
}

}  // namespace cellplan::path
