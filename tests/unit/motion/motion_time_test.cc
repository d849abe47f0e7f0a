#include "common/motion/motion_time.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace cellplan::motion {
namespace {

TEST(JointMoveTime, TrapezoidalWhenCruiseSpeedIsReached) {
  // d = 2 rad, v = 1, a = 2: d >= v^2/a = 0.5, so t = 2/1 + 1/2.
  EXPECT_DOUBLE_EQ(JointMoveTime(2.0, 1.0, 2.0), 2.5);
  EXPECT_DOUBLE_EQ(JointMoveTime(-2.0, 1.0, 2.0), 2.5);
}

TEST(JointMoveTime, TriangularWhenCruiseSpeedIsNotReached) {
  // d = 0.125 < 0.5: t = 2 sqrt(d / a) = 2 sqrt(0.0625) = 0.5.
  EXPECT_DOUBLE_EQ(JointMoveTime(0.125, 1.0, 2.0), 0.5);
  EXPECT_DOUBLE_EQ(JointMoveTime(0.0, 1.0, 2.0), 0.0);
}

TEST(JointMoveTime, ContinuousAtTheSwitch) {
  const double v = 3.0, a = 5.0, d = v * v / a;
  EXPECT_NEAR(JointMoveTime(d * (1 - 1e-12), v, a), JointMoveTime(d, v, a), 1e-9);
}

TEST(MoveTime, IsTheSlowestJoint) {
  const std::vector<double> from{0, 0, 0}, to{0.1, -2.0, 0.5};
  const std::vector<double> v{1, 1, 1}, a{2, 2, 2};
  EXPECT_DOUBLE_EQ(MoveTime(from, to, v, a), 2.5);
}

TEST(SynchronisedProfile, ReachesTheGoalAtTheDurationWithinLimits) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> dist(-3.0, 3.0), stretch(1.0, 3.0);
  for (int i = 0; i < 1000; ++i) {
    const double d = dist(rng), v = 1.5, a = 4.0;
    const double t_min = JointMoveTime(d, v, a);
    const double duration = t_min * stretch(rng);
    const TrapezoidProfile p = MakeSynchronisedProfile(d, duration, v, a);
    double x, xd, xdd;
    p.Sample(0.0, &x, &xd, &xdd);
    EXPECT_NEAR(x, 0.0, 1e-12);
    EXPECT_NEAR(xd, 0.0, 1e-12);
    p.Sample(duration, &x, &xd, &xdd);
    EXPECT_NEAR(x, d, 1e-9);
    EXPECT_NEAR(xd, 0.0, 1e-9);
    double prev = 0.0;
    for (int k = 1; k <= 200; ++k) {
      p.Sample(duration * k / 200.0, &x, &xd, &xdd);
      EXPECT_LE(std::abs(xd), v * (1 + 1e-9));
      EXPECT_LE(std::abs(xdd), a * (1 + 1e-9));
      EXPECT_GE((x - prev) * (d >= 0 ? 1 : -1), -1e-12);  // monotone
      prev = x;
    }
  }
}

TEST(SynchronisedProfile, AtMinimumTimeMatchesTheFastestProfile) {
  const TrapezoidProfile p = MakeSynchronisedProfile(2.0, JointMoveTime(2.0, 1.0, 2.0), 1.0, 2.0);
  EXPECT_NEAR(p.v_peak, 1.0, 1e-9);
  EXPECT_NEAR(p.accel, 2.0, 1e-9);
}

}  // namespace
}  // namespace cellplan::motion
