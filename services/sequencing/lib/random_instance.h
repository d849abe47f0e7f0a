#pragma once
// Random sequencing instances like the thesis's: configurations uniform within joint limits.
// Used by tests and benchmarks; deterministic for a seed.
#include <cstdint>
#include <vector>

#include "services/sequencing/lib/sequencing_problem.h"

namespace cellplan::sequencing {

struct RandomInstanceSpec {
  int workpieces = 5;
  int grasp_configs = 5;    // per workpiece
  int putaway_configs = 5;  // per workpiece
  std::vector<double> lower, upper;  // joint limits; their size is the joint count
  std::vector<double> v_max, a_max;
  double dwell_s = 0;
  // Each ordered pair (i < j) gets "i before j" with this probability (acyclic by construction).
  double precedence_probability = 0;
  // Each move of the graph is forbidden with this probability.
  double forbidden_probability = 0;
  uint64_t seed = 1;
};

// UR5-like defaults: limits +-2pi (elbow +-pi), 180 deg/s, pi rad/s^2.
RandomInstanceSpec Ur5LikeSpec(int workpieces, int configs, uint64_t seed);

SequencingProblem MakeRandomInstance(const RandomInstanceSpec& spec);

}  // namespace cellplan::sequencing
