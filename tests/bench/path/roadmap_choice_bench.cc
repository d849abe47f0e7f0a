// Which roadmap planner: OMPL's PRM, PRM*, LazyPRM and LazyPRM* against cellplan's own lazy roadmap
// (services/path/lib/roadmap.h), on the same demo-cell queries with the same collision checker.
// Prints a markdown table (not a ctest test): build/bin/roadmap_choice_bench [--quick]
//
// Every planner gets the same build time: cellplan's roadmap is built first (its production node
// count, every edge checked) and its build time is then every OMPL planner's. PRM and PRM* grow
// their roadmap for that long (growRoadmap: nodes and edges checked); LazyPRM and LazyPRM* add
// collision-free milestones with unchecked edges (Pregrown) for that long, at most as many as
// cellplan's roadmap has (see Pregrown), and, as they are made
// to, keep growing during queries. Every query has 1 s; every answer is re-checked
// densely with cellplan's own validator and its raw (unsmoothed) cost compared with the straight
// move.
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>

#include "common/kinematics/forward_kinematics.h"
#include "services/path/lib/dense_validator.h"
#include "services/path/lib/roadmap.h"
#include "tests/unit/path/demo_util.h"

namespace {

using namespace cellplan;
using path::Joints;
using path::PlanningSpace;
using Clock = std::chrono::steady_clock;
namespace ob = ompl::base;
namespace og = ompl::geometric;

struct Pair {
  Joints a, b;
};

// A lazy planner whose roadmap can be grown before the first query, as PRM's growRoadmap does:
// uniform collision-free samples added as milestones, their edges unchecked (the planner checks
// the edges a query uses), as cellplan's roadmap samples free nodes and links them unchecked.
// At most `max_nodes` (cellplan's node count): two uncapped versions (2 s of growth: unchecked,
// then free nodes) each ran over 5 minutes inside LazyPRM::constructSolution, which relabels the
// graph's components after every invalid edge it removes and does not look at the termination
// condition, before they were stopped.
template <class Lazy>
class Pregrown : public Lazy {
 public:
  using Lazy::Lazy;
  size_t max_nodes = 0;
  void Grow(double seconds) {
    const ob::StateSamplerPtr sampler = this->si_->allocStateSampler();
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    ob::State* s = this->si_->allocState();
    for (size_t added = 0; Clock::now() < end && added < max_nodes;) {
      sampler->sampleUniform(s);
      if (!this->si_->isValid(s)) continue;
      this->addMilestone(s);  // the roadmap owns s now
      ++added;
      s = this->si_->allocState();
    }
    this->si_->freeState(s);
  }
};

struct Row {
  std::string name;
  double build_s = 0;
  size_t nodes = 0;
  int ok = 0, n = 0;
  std::vector<double> ms;
  double cost_ratio_sum = 0;
};

double Pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

double PathCost(const PlanningSpace& s, const std::vector<Joints>& p) {
  double c = 0;
  for (size_t i = 1; i < p.size(); ++i) c += path::MotionCost(s, p[i - 1], p[i]);
  return c;
}

void Record(Row* row, const PlanningSpace& space, const Pair& q, const std::vector<Joints>& p,
            double ms) {
  ++row->n;
  row->ms.push_back(ms);
  if (p.size() < 2 || !path::CheckPath(space, p).valid) return;
  ++row->ok;
  const double straight = path::MotionCost(space, q.a, q.b);
  if (straight > 1e-9) row->cost_ratio_sum += PathCost(space, p) / straight;
}

template <class Planner>
Row RunOmpl(const std::string& name, const PlanningSpace& space, const std::vector<Pair>& pairs,
            double build_s, bool grow_first, size_t max_nodes = 0) {
  auto ss_space = std::make_shared<ob::RealVectorStateSpace>(path::kDof);
  ob::RealVectorBounds bounds(path::kDof);
  for (int j = 0; j < path::kDof; ++j) {
    bounds.setLow(j, space.lower[j]);
    bounds.setHigh(j, space.upper[j]);
  }
  ss_space->setBounds(bounds);
  og::SimpleSetup ss(ss_space);
  ss.setStateValidityChecker([&space](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    Joints q;
    for (int j = 0; j < path::kDof; ++j) q[j] = v->values[j];
    return space.IsValid(q);
  });
  // The same 1 degree motion-check step as cellplan's roadmap edges.
  ss.getSpaceInformation()->setStateValidityCheckingResolution((M_PI / 180) /
                                                               ss_space->getMaximumExtent());
  auto planner = std::make_shared<Planner>(ss.getSpaceInformation());
  ss.setPlanner(planner);
  ss.setup();
  Row row;
  row.name = name;
  const auto t0 = Clock::now();
  if constexpr (requires { planner->growRoadmap(build_s); }) {
    if (grow_first) planner->growRoadmap(build_s);
  } else if constexpr (requires { planner->Grow(build_s); }) {
    planner->max_nodes = max_nodes;
    if (grow_first) planner->Grow(build_s);
  }
  row.build_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::fprintf(stderr, "[roadmap_choice_bench] %s: built in %.2f s\n", name.c_str(), row.build_s);
  for (const Pair& q : pairs) {
    ob::ScopedState<> s(ss_space), g(ss_space);
    for (int j = 0; j < path::kDof; ++j) {
      s[j] = q.a[j];
      g[j] = q.b[j];
    }
    ss.setStartAndGoalStates(s, g);
    const auto tq = Clock::now();
    const ob::PlannerStatus st = ss.solve(1.0);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - tq).count();
    std::vector<Joints> p;
    if (st == ob::PlannerStatus::EXACT_SOLUTION) {
      const og::PathGeometric& sol = ss.getSolutionPath();
      for (size_t i = 0; i < sol.getStateCount(); ++i) {
        const auto* v = sol.getState(i)->as<ob::RealVectorStateSpace::StateType>();
        Joints x;
        for (int j = 0; j < path::kDof; ++j) x[j] = v->values[j];
        p.push_back(x);
      }
    }
    Record(&row, space, q, p, ms);
    planner->clearQuery();
    ss.getProblemDefinition()->clearSolutionPaths();
  }
  ob::PlannerData data(ss.getSpaceInformation());
  planner->getPlannerData(data);
  row.nodes = data.numVertices();
  return row;
}

Row RunOwn(const PlanningSpace& space, const std::vector<Pair>& pairs, int nodes) {
  Row row;
  row.name = "cellplan lazy roadmap (" + std::to_string(nodes) + " nodes, edges pre-checked)";
  path::RoadmapOptions o;
  o.num_nodes = nodes;
  o.seed = 7;
  const auto t0 = Clock::now();
  auto roadmap = path::Roadmap::Sample(space, o);
  roadmap->ValidateAllEdges(space);
  row.build_s = std::chrono::duration<double>(Clock::now() - t0).count();
  row.nodes = roadmap->nodes().size();
  for (const Pair& q : pairs) {
    const auto tq = Clock::now();
    const auto r = roadmap->Query(space, q.a, q.b, tq + std::chrono::seconds(1));
    Record(&row, space, q, r.status == path::RoadmapQueryStatus::kFound ? r.path : std::vector<Joints>{},
           std::chrono::duration<double, std::milli>(Clock::now() - tq).count());
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && !std::strcmp(argv[1], "--quick");
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  ompl::RNG::setSeed(7);  // OMPL takes one global seed per process, before any sampling
  const config::CellFile file = path::testing::LoadDemoCell();
  const kinematics::RobotModel robot = kinematics::RobotFromProto(file.robot);
  const auto model_ptr = collision::CollisionModelFromProto(file.robot, file.cell);
  const collision::CollisionModel& model = *model_ptr;
  PlanningSpace space;
  space.lower = robot.lower;
  space.upper = robot.upper;
  space.v_max = robot.v_max;
  space.a_max = robot.a_max;
  space.check = [&model](const Joints& q) {
    const auto r = model.Check(q, "");
    return r.in_collision ? path::StateCheck{false, r.body_a, r.body_b} : path::StateCheck{};
  };
  space.tcp = [&robot](const Joints& q) {
    return Eigen::Vector3d(kinematics::ForwardKinematics(robot, q).translation());
  };

  // Task-like queries, empty-handed: a tray grasp to a fixture put-down (and back), by IK.
  std::mt19937_64 rng(424242);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<Pair> pairs;
  const size_t want = quick ? 20 : 60;
  while (pairs.size() < want) {
    const double gx = 0.25 + 0.3 * unit(rng), gy = -0.40 + 0.2 * unit(rng), yaw = M_PI * unit(rng);
    const double px = 0.30 + 0.05 * std::floor(5 * unit(rng));
    const double py = 0.175 + 0.05 * std::floor(8 * unit(rng));
    auto g = path::testing::TopDownConfig(robot, model, gx, gy, 0.04, yaw, "", path::testing::Home());
    if (!g) continue;
    auto p = path::testing::TopDownConfig(robot, model, px, py, 0.06, 0, "", *g);
    if (!p) continue;
    pairs.push_back(pairs.size() % 2 ? Pair{*p, *g} : Pair{*g, *p});
  }

  std::vector<Row> rows;
  rows.push_back(RunOwn(space, pairs, quick ? 600 : 1500));
  const double build_s = rows[0].build_s;  // every planner's build time
  rows.push_back(RunOmpl<og::PRM>("OMPL PRM (grown first)", space, pairs, build_s, true));
  rows.push_back(RunOmpl<og::PRMstar>("OMPL PRM* (grown first)", space, pairs, build_s, true));
  rows.push_back(RunOmpl<Pregrown<og::LazyPRM>>("OMPL LazyPRM (grown first, edges lazy; grows while querying)",
                                                space, pairs, build_s, true, rows[0].nodes));
  rows.push_back(RunOmpl<Pregrown<og::LazyPRMstar>>(
      "OMPL LazyPRM* (grown first, edges lazy; grows while querying)", space, pairs, build_s, true,
      rows[0].nodes));

  std::printf("Demo cell, empty-handed, %zu task-like queries (tray grasp <-> fixture put-down, by "
              "IK), the same FCL checker and a 1 degree motion-check step for all; every planner "
              "built for %.2f s first (cellplan's build time: PRM/PRM* grow, checked; "
              "LazyPRM/LazyPRM* add free milestones, edges unchecked, up to cellplan's node count); 1 s per query; success = the raw path "
              "passes cellplan's dense re-check; cost = raw path's time-like length / the straight "
              "move's (no smoothing).\n\n",
              pairs.size(), build_s);
  std::printf("| roadmap planner | build s | nodes | success | median query ms | p95 query ms | raw cost / straight |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    std::printf("| %s | %.2f | %zu | %d/%d | %.2f | %.2f | %.3f |\n", r.name.c_str(), r.build_s,
                r.nodes, r.ok, r.n, Pct(r.ms, 0.5), Pct(r.ms, 0.95),
                r.ok ? r.cost_ratio_sum / r.ok : 0.0);
  }
  return 0;
}
