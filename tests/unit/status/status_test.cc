#include "common/status/status.h"

#include <gtest/gtest.h>

namespace cellplan {
namespace {

TEST(Status, DefaultIsOk) {
  EXPECT_TRUE(Status{}.ok());
  EXPECT_EQ(Status::Ok().ToString(), "OK");
}

TEST(Status, ToStringNamesCodeFieldAndMessage) {
  const Status s = InvalidArgument("workpieces[3].grasp_poses[0]", "rotation is not orthonormal");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.ToString(),
            "INVALID_ARGUMENT: workpieces[3].grasp_poses[0]: rotation is not orthonormal");
}

TEST(Status, CodesMatchTheWireNumbers) {
  EXPECT_EQ(static_cast<int>(StatusCode::kInvalidArgument), 3);
  EXPECT_EQ(static_cast<int>(StatusCode::kFailedPrecondition), 9);
  EXPECT_EQ(static_cast<int>(StatusCode::kUnavailable), 14);
  EXPECT_STREQ(StatusCodeName(StatusCode::kDeadlineExceeded), "DEADLINE_EXCEEDED");
  EXPECT_STREQ(StatusCodeName(static_cast<StatusCode>(99)), "UNKNOWN");
}

TEST(StatusError, CarriesTheStatus) {
  try {
    ThrowInvalidArgument("robot.v_max[2]", "must be positive, got -1");
    FAIL() << "did not throw";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field, "robot.v_max[2]");
    EXPECT_STREQ(e.what(), "INVALID_ARGUMENT: robot.v_max[2]: must be positive, got -1");
  }
}

}  // namespace
}  // namespace cellplan
