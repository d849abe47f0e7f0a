#pragma once
// Caps on how many items of a kind one request may carry, beside the time budgets
// (budget_check.h): above a cap the request is INVALID_ARGUMENT naming the field and the cap, so no
// request makes a service do unbounded work. Documented in proto/cellplan/v1/types.proto.
#include <cstddef>

namespace cellplan::limits {

inline constexpr size_t kMaxCoveringSpheresPerShape = 20000;   // LinkShape.spheres
inline constexpr size_t kMaxCoveringSpheresPerRobot = 100000;  // over all of RobotModel.links

}  // namespace cellplan::limits
