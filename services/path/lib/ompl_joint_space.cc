#include "services/path/lib/ompl_joint_space.h"

namespace cellplan::path {

std::shared_ptr<ompl::base::RealVectorStateSpace> JointStateSpace(const PlanningSpace& space) {
  auto state_space = std::make_shared<ompl::base::RealVectorStateSpace>(kDof);
  ompl::base::RealVectorBounds bounds(kDof);
  for (int j = 0; j < kDof; ++j) {
    bounds.setLow(j, space.lower[j]);
    bounds.setHigh(j, space.upper[j]);
  }
  state_space->setBounds(bounds);
  return state_space;
}

}  // namespace cellplan::path
