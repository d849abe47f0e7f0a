// Time-optimal timing along blended paths: geometry of the blends, limits at dense samples, rest at
// the ends, bounded deviation from the polyline, optimality, and that blends which would collide
// are not executed.
#include <gtest/gtest.h>

#include <random>
#include <span>

#include "common/motion/motion_time.h"
#include "services/path/lib/blended_path.h"
#include "services/path/lib/dense_validator.h"
#include "services/path/lib/path_velocity.h"
#include "services/path/lib/time_parameterization.h"

namespace cellplan::path {
namespace {

Joints J(double a, double b, double c = 0, double d = 0, double e = 0, double f = 0) {
  Joints q;
  q << a, b, c, d, e, f;
  return q;
}

PlanningSpace FreeSpace() {
  PlanningSpace s;
  s.v_max << 3.1, 3.1, 3.1, 6.2, 6.2, 6.2;
  s.a_max << 2, 2, 3, 8, 8, 8;
  s.check = [](const Joints&) { return StateCheck{}; };
  return s;
}

// Random polylines of the planner's scale: 3-8 waypoints, legs of about 1 rad, corners of every angle.
std::vector<std::vector<Joints>> RandomPaths(int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> len(3, 8);
  std::vector<std::vector<Joints>> out;
  for (int c = 0; c < count; ++c) {
    std::vector<Joints> p;
    const int n = len(rng);
    for (int i = 0; i < n; ++i) p.push_back(J(u(rng), u(rng), u(rng), u(rng), u(rng), u(rng)));
    out.push_back(p);
  }
  return out;
}

double DistanceToPolyline(const std::vector<Joints>& w, const Joints& q) {
  double best = 1e18;
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    const Joints d = w[i + 1] - w[i];
    const double t = std::clamp(d.dot(q - w[i]) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (w[i] + t * d - q).norm());
  }
  return best;
}

TEST(BlendedPath, IsContinuousWithContinuousTangentAndBoundedDeviation) {
  for (const auto& w : RandomPaths(50, 3)) {
    const double dev = 0.2;
    const BlendedPath bp(w, std::vector<double>(w.size(), dev));
    const auto& pc = bp.Pieces();
    Joints q0, d0;
    pc.front().Eval(0, &q0, &d0, nullptr);
    EXPECT_LT((q0 - w.front()).norm(), 1e-12);
    pc.back().Eval(bp.Length(), &q0, nullptr, nullptr);
    EXPECT_LT((q0 - w.back()).norm(), 1e-9);
    for (size_t k = 1; k < pc.size(); ++k) {
      Joints qa, da, qb, db;
      pc[k - 1].Eval(pc[k].s0, &qa, &da, nullptr);
      pc[k].Eval(pc[k].s0, &qb, &db, nullptr);
      EXPECT_LT((qa - qb).norm(), 1e-9) << "gap at piece " << k;
      EXPECT_LT((da - db).norm(), 1e-9) << "tangent jump at piece " << k;
      EXPECT_NEAR(pc[k - 1].s0 + pc[k - 1].length, pc[k].s0, 1e-12);
    }
    EXPECT_TRUE(bp.Stops().empty());
    for (double s = 0; s < bp.Length(); s += 0.01) {
      Joints q;
      bp.Eval(s, &q);
      EXPECT_LE(DistanceToPolyline(w, q), dev + 1e-9);
    }
  }
}

TEST(BlendedPath, ZeroDeviationAndReversalsAreStops) {
  const std::vector<Joints> w = {J(0, 0), J(1, 0), J(1, 1), J(0, 1)};
  EXPECT_EQ(BlendedPath(w, {0, 0, 0.1, 0}).Stops().size(), 1u);
  const std::vector<Joints> back = {J(0, 0), J(1, 0), J(0.5, 0)};
  EXPECT_EQ(BlendedPath(back, {0, 0.1, 0}).Stops().size(), 1u);
  const std::vector<Joints> straight = {J(0, 0), J(1, 0), J(2, 0)};
  const BlendedPath s(straight, {0, 0.1, 0});
  EXPECT_TRUE(s.Stops().empty());
  EXPECT_EQ(s.ArcOfWaypoint(1), -1);
  EXPECT_NEAR(s.Length(), 2, 1e-12);
}

// Dense samples of the timed trajectory (1 ms) respect the limits; finite differences agree with
// the reported velocities and accelerations; the ends are exact and at rest.
void ExpectWithinLimits(const PlanningSpace& s, const std::vector<Joints>& w, const Trajectory& t,
                        double accel_tol) {
  ASSERT_GE(t.points.size(), 2u);
  EXPECT_EQ(t.points.front().q, w.front());
  EXPECT_EQ(t.points.back().q, w.back());
  EXPECT_EQ(t.points.front().qd, Joints::Zero());
  EXPECT_EQ(t.points.back().qd, Joints::Zero());
  EXPECT_NEAR(t.points.back().t, t.duration, 1e-12);
  for (size_t i = 0; i < t.points.size(); ++i) {
    const TimedPoint& p = t.points[i];
    for (int j = 0; j < kDof; ++j) {
      ASSERT_LE(std::abs(p.qd[j]), s.v_max[j] * (1 + 1e-9)) << "t=" << p.t << " joint " << j;
      ASSERT_LE(std::abs(p.qdd[j]), s.a_max[j] * (1 + accel_tol)) << "t=" << p.t << " joint " << j;
    }
    if (i == 0) continue;
    const TimedPoint& o = t.points[i - 1];
    const double dt = p.t - o.t;
    ASSERT_GT(dt, 0);
    for (int j = 0; j < kDof; ++j) {
      // Velocity is continuous and changes no faster than the acceleration limit.
      ASSERT_LE(std::abs(p.qd[j] - o.qd[j]), s.a_max[j] * (1 + accel_tol) * dt + 1e-9)
          << "t=" << p.t << " joint " << j;
      // Positions advance by the mean reported velocity (second-order accurate).
      ASSERT_NEAR(p.q[j] - o.q[j], 0.5 * (p.qd[j] + o.qd[j]) * dt, s.a_max[j] * dt * dt + 1e-9);
    }
  }
}

TEST(TimeOptimal, RespectsLimitsAtDenseSamplesAndStaysNearThePolyline) {
  const PlanningSpace s = FreeSpace();
  TimingOptions o;
  o.sample_period = 0.001;
  for (const auto& w : RandomPaths(40, 11)) {
    const Trajectory t = TimeParameterize(s, w, o);
    ExpectWithinLimits(s, w, t, 1e-6);
    EXPECT_EQ(t.stops, 0);
    EXPECT_LE(t.max_deviation, o.max_deviation + 1e-9);
    for (const TimedPoint& p : t.points) EXPECT_LE(DistanceToPolyline(w, p.q), o.max_deviation + 1e-9);
  }
}

TEST(TimeOptimal, SomeLimitIsActiveAlmostEverywhere) {
  // Time-optimal means bang-bang: at almost every instant one joint is at its velocity or
  // acceleration limit (the exceptions are the grid's switching intervals).
  const PlanningSpace s = FreeSpace();
  TimingOptions o;
  o.sample_period = 0.002;
  int active = 0, total = 0;
  for (const auto& w : RandomPaths(20, 5)) {
    const Trajectory t = TimeParameterize(s, w, o);
    for (size_t i = 1; i + 1 < t.points.size(); ++i) {
      const TimedPoint& p = t.points[i];
      const double r = std::max((p.qd.cwiseAbs().array() / s.v_max.array()).maxCoeff(),
                                (p.qdd.cwiseAbs().array() / s.a_max.array()).maxCoeff());
      active += r > 0.98;
      ++total;
    }
  }
  EXPECT_GT(active, 0.95 * total) << active << " of " << total;
}

TEST(TimeOptimal, CollinearWaypointsCostNothing) {
  const PlanningSpace s = FreeSpace();
  const std::vector<Joints> one = {J(0, 0, 0), J(2, 1, -1)};
  const std::vector<Joints> many = {J(0, 0, 0), J(0.5, 0.25, -0.25), J(1, 0.5, -0.5), J(2, 1, -1)};
  const double d1 = TimeParameterize(s, one).duration, dn = TimeParameterize(s, many).duration;
  EXPECT_NEAR(dn, d1, 0.005 * d1);
  EXPECT_GE(dn, d1 - 1e-9);  // the closed-form single move is the optimum on that line
}

TEST(TimeOptimal, SingleMoveIsTheStraightMoveTimeWhenLimitRatiosAgree) {
  PlanningSpace s = FreeSpace();
  s.v_max = Joints::Constant(M_PI);
  s.a_max = Joints::Constant(2 * M_PI);
  const Joints a = J(0.5, 0, 1), b = J(2.0, -1, 0.2, 0.4);
  const Trajectory t = TimeParameterize(s, {a, b});
  EXPECT_NEAR(t.duration,
              motion::MoveTime(std::span<const double>(a.data(), 6), std::span<const double>(b.data(), 6),
                               std::span<const double>(s.v_max.data(), 6),
                               std::span<const double>(s.a_max.data(), 6)),
              1e-9);
  // And it stays on the segment (the executed path is the checked one).
  for (const TimedPoint& p : t.points) EXPECT_LT(DistanceToPolyline({a, b}, p.q), 1e-12);
}

TEST(TimeOptimal, BeatsStoppingAndTheParabolicBlendsOnTheSamePaths) {
  const PlanningSpace s = FreeSpace();
  TimingOptions stop, lspb;
  stop.blend = false;
  lspb.method = TimingMethod::kParabolicBlends;
  // A fixed arc is not always faster than a stop on its own corner (it turns at speed, which costs
  // centripetal acceleration), but over many paths it is, and so against the parabolic blends.
  double sum_new = 0, sum_lspb = 0, sum_stop = 0;
  for (const auto& w : RandomPaths(40, 21)) {
    sum_new += TimeParameterize(s, w).duration;
    sum_stop += TimeParameterize(s, w, stop).duration;
    sum_lspb += TimeParameterize(s, w, lspb).duration;
  }
  EXPECT_LT(sum_new, 0.9 * sum_stop);
  EXPECT_LT(sum_new, sum_lspb);
}

TEST(TimeOptimal, StopsAtSharpCornersAreAtRest) {
  const PlanningSpace s = FreeSpace();
  TimingOptions o;
  o.blend = false;
  o.sample_period = 0.001;
  const std::vector<Joints> w = {J(0, 0), J(1, 0), J(1, 1)};
  const Trajectory t = TimeParameterize(s, w, o);
  EXPECT_EQ(t.stops, 1);
  ExpectWithinLimits(s, w, t, 1e-9);
  // Passing the corner the speed drops to (near) zero: within one sample of rest.
  double slowest = 1e9;
  for (const TimedPoint& p : t.points) {
    if ((p.q - w[1]).norm() < 0.01) slowest = std::min(slowest, p.qd.norm());
  }
  EXPECT_LT(slowest, 2.0 * 0.001 * 2);
}

TEST(TimeOptimal, BlendThatWouldCollideShrinksAndTheExecutedPathIsFree) {
  PlanningSpace s = FreeSpace();
  // A pillar near the corner (1, 1): the full 0.1 rad blend cuts into it, a quarter of it does not.
  s.check = [](const Joints& q) {
    const bool bad = (Eigen::Vector2d(q[0], q[1]) - Eigen::Vector2d(0.93, 0.93)).norm() < 0.03;
    return bad ? StateCheck{false, "a", "pillar"} : StateCheck{};
  };
  const std::vector<Joints> w = {J(0, 1), J(1, 1), J(1, 0)};
  ASSERT_TRUE(CheckPath(s, w).valid);
  TimingOptions o;
  o.max_deviation = 0.1;
  o.sample_period = 0.001;
  const Trajectory t = TimeParameterize(s, w, o);
  EXPECT_EQ(t.stops, 0);
  EXPECT_EQ(t.blends, 1);
  EXPECT_LT(t.max_deviation, o.max_deviation / 2);
  EXPECT_GT(t.blend_states_checked, 0);
  // The executed path, densely: every sample and every chord between samples is free.
  std::vector<Joints> executed;
  for (const TimedPoint& p : t.points) executed.push_back(p.q);
  EXPECT_TRUE(CheckPath(s, executed).valid);
  // Without the check the same blend would have hit the pillar.
  o.check_blends = false;
  executed.clear();
  for (const TimedPoint& p : TimeParameterize(s, w, o).points) executed.push_back(p.q);
  EXPECT_FALSE(CheckPath(s, executed).valid);
}

TEST(TimeOptimal, CornerInsideAnObstacleBecomesAStop) {
  PlanningSpace s = FreeSpace();
  // Free only on the two axes' segments: any rounding of the corner (1, 0) collides.
  s.check = [](const Joints& q) {
    const bool bad = q[0] < 0.999 && q[1] > 1e-3 && q[1] < 0.999;
    return bad ? StateCheck{false, "a", "b"} : StateCheck{};
  };
  const std::vector<Joints> w = {J(0, 0), J(1, 0), J(1, 1)};
  TimingOptions o;
  o.sample_period = 0.001;
  const Trajectory t = TimeParameterize(s, w, o);
  EXPECT_EQ(t.stops, 1);
  for (const TimedPoint& p : t.points) EXPECT_TRUE(s.IsValid(p.q)) << p.q.transpose();
  ExpectWithinLimits(s, w, t, 1e-9);
}

TEST(TimeOptimal, BlendedDurationIsTheUncheckedDuration) {
  const PlanningSpace s = FreeSpace();
  TimingOptions o;
  o.check_blends = false;
  o.sample_period = 1e9;
  for (const auto& w : RandomPaths(10, 8)) {
    EXPECT_NEAR(BlendedDuration(s, w), TimeParameterize(s, w, o).duration, 1e-12);
  }
}

}  // namespace
}  // namespace cellplan::path
