#pragma once
// The joint box as an OMPL state space: the one place its bounds are set, for the RRT-Connect
// fallback and for the benchmarks' OMPL baselines.
#include <memory>

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include "services/path/lib/planning_space.h"

namespace cellplan::path {

std::shared_ptr<ompl::base::RealVectorStateSpace> JointStateSpace(const PlanningSpace& space);

}  // namespace cellplan::path
