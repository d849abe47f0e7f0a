// The bump-detour search (bump_detour.h) on a synthetic joint space with a "post": blocked while
// joint 0 crosses [-0.2, 0.2] unless joint 1 is lifted above 0.5.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "common/motion/motion_time.h"
#include "services/path/lib/bump_detour.h"
#include "services/path/lib/roadmap.h"
#include "services/path/lib/segment_planner.h"

namespace cellplan::path {
namespace {

using Clock = concurrency::ThreadCpuClock;

PlanningSpace PostSpace() {
  PlanningSpace s;
  s.lower = Joints::Constant(-M_PI);
  s.upper = Joints::Constant(M_PI);
  s.v_max = Joints::Constant(M_PI);
  s.a_max = Joints::Constant(M_PI);
  s.check = [](const Joints& q) {
    if (std::abs(q[0]) < 0.2 && q[1] < 0.5) return StateCheck{false, "forearm", "post"};
    return StateCheck{};
  };
  return s;
}

Joints J(double a, double b) {
  Joints q = Joints::Zero();
  q[0] = a;
  q[1] = b;
  return q;
}

// 0.05 deg steps along every segment of the polyline.
bool FineValid(const PlanningSpace& s, const std::vector<Joints>& path) {
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double span = (path[i + 1] - path[i]).cwiseAbs().maxCoeff();
    const int n = std::max(1, static_cast<int>(std::ceil(span / (0.05 * M_PI / 180))));
    for (int k = 0; k <= n; ++k) {
      if (!s.IsValid(path[i] + (path[i + 1] - path[i]) * (double(k) / n))) return false;
    }
  }
  return true;
}

Clock::time_point Far() { return Clock::now() + std::chrono::seconds(30); }

TEST(BumpDetour, PassesThePostAtLittleMoreThanTheStraightMove) {
  const PlanningSpace s = PostSpace();
  const Joints a = J(-1.5, 0), b = J(1.5, 0);
  ASSERT_FALSE(CheckMotion(s, a, b).valid);
  BumpDetourOptions o;
  o.seed = 3;
  const BumpDetour d = FindBumpDetour(s, a, b, o, Far());
  ASSERT_FALSE(d.path.empty()) << d.candidates << " candidates";
  EXPECT_GE(d.path.size(), 3u);
  EXPECT_EQ(d.path.front(), a);
  EXPECT_EQ(d.path.back(), b);
  EXPECT_TRUE(FineValid(s, d.path));
  // Its duration is the executed one: the timing of the path as the planner times it.
  EXPECT_NEAR(d.duration, TimeParameterize(s, d.path).duration, 1e-9);
  EXPECT_NEAR(d.straight, motion::MoveTime(a, b, s.v_max, s.a_max), 1e-9);
  // Joint 1 lifts 0.5 rad and back while joint 0 travels 3 rad: nearly free.
  EXPECT_LT(d.duration, 1.1 * d.straight);
  EXPECT_GE(d.duration, d.straight - 1e-9);
  EXPECT_LE(d.candidates, o.max_candidates);
}

TEST(BumpDetour, SameSeedSamePath) {
  const PlanningSpace s = PostSpace();
  BumpDetourOptions o;
  o.seed = 11;
  const BumpDetour x = FindBumpDetour(s, J(-1, 0.1), J(1.2, -0.1), o, Far());
  const BumpDetour y = FindBumpDetour(s, J(-1, 0.1), J(1.2, -0.1), o, Far());
  ASSERT_FALSE(x.path.empty());
  EXPECT_EQ(x.path, y.path);
  EXPECT_EQ(x.candidates, y.candidates);
}

TEST(BumpDetour, NoneWhenNoOffsetWithinTheRangeClearsTheObstacle) {
  PlanningSpace s = PostSpace();
  s.check = [](const Joints& q) {  // a wall: no lift clears it
    return std::abs(q[0]) < 0.2 ? StateCheck{false, "forearm", "wall"} : StateCheck{};
  };
  BumpDetourOptions o;
  o.max_candidates = 100;
  o.max_candidates_without_detour = 30;  // gives up early: nothing found in 30 draws
  const BumpDetour d = FindBumpDetour(s, J(-1, 0), J(1, 0), o, Far());
  EXPECT_TRUE(d.path.empty());
  EXPECT_EQ(d.candidates, 30);
  EXPECT_EQ(d.dense_checked, 0);
}

TEST(BumpDetour, ViaPointsStayWithinTheJointLimits) {
  PlanningSpace s = PostSpace();
  s.upper[1] = 0.7;  // a lift above 0.7 would leave the limits
  s.lower[1] = -0.1;
  BumpDetourOptions o;
  o.seed = 5;
  o.max_candidates = o.max_candidates_without_detour = 400;  // the lifts that fit are few
  const BumpDetour d = FindBumpDetour(s, J(-1, 0), J(1, 0), o, Far());
  ASSERT_FALSE(d.path.empty());
  for (const Joints& q : d.path) EXPECT_TRUE(s.WithinLimits(q));
}

TEST(BumpDetour, AnExpiredCpuBudgetDrawsNothing) {
  const BumpDetour d =
      FindBumpDetour(PostSpace(), J(-1, 0), J(1, 0), BumpDetourOptions{}, Clock::now());
  EXPECT_TRUE(d.path.empty());
  EXPECT_EQ(d.candidates, 0);
}

TEST(SegmentPlannerBump, TakesTheBumpAndItBeatsTheRoadmapsDetour) {
  const PlanningSpace s = PostSpace();
  RoadmapOptions ro;
  ro.num_nodes = 300;
  ro.seed = 7;
  const auto roadmap = Roadmap::Sample(s, ro);
  ASSERT_TRUE(roadmap);
  SegmentRequest req;
  req.start = J(-1.5, 0);
  req.goal = J(1.5, 0.2);
  req.seed = 2;
  const SegmentResult with = PlanOneSegment(s, roadmap.get(), req);
  ASSERT_EQ(with.outcome, SegmentOutcome::kPlanned) << with.detail;
  EXPECT_EQ(with.planner, "bump") << with.tried;
  EXPECT_NE(with.tried.find("bump:ok"), std::string::npos) << with.tried;
  EXPECT_EQ(with.tried.find("roadmap"), std::string::npos) << with.tried;  // not asked
  EXPECT_TRUE(FineValid(s, with.waypoints));
  EXPECT_EQ(with.waypoints.front(), req.start);
  EXPECT_EQ(with.waypoints.back(), req.goal);
  req.bump_candidates = 0;
  const SegmentResult without = PlanOneSegment(s, roadmap.get(), req);
  ASSERT_EQ(without.outcome, SegmentOutcome::kPlanned) << without.detail;
  EXPECT_NE(without.planner, "bump");
  EXPECT_EQ(without.tried.find("bump"), std::string::npos) << without.tried;
  EXPECT_LT(with.trajectory.duration, without.trajectory.duration);
}

TEST(SegmentPlannerBump, ASlowBumpIsTakenWhenThereIsNoRoadmap) {
  PlanningSpace s = PostSpace();
  s.check = [](const Joints& q) {  // a tall post across a short move: the lift costs time
    if (std::abs(q[0]) < 0.2 && q[1] < 0.6) return StateCheck{false, "forearm", "post"};
    return StateCheck{};
  };
  SegmentRequest req;
  req.start = J(-0.6, 0);
  req.goal = J(0.6, 0);
  req.seed = 4;
  const SegmentResult r = PlanOneSegment(s, nullptr, req);
  ASSERT_EQ(r.outcome, SegmentOutcome::kPlanned) << r.detail;
  EXPECT_EQ(r.planner, "bump") << r.tried;
  EXPECT_NE(r.tried.find("bump:slow"), std::string::npos) << r.tried;
  EXPECT_NE(r.tried.find("bump:taken"), std::string::npos) << r.tried;
  EXPECT_EQ(r.tried.find("rrtconnect"), std::string::npos) << r.tried;
  EXPECT_GT(r.trajectory.duration, kBumpAcceptRatio * r.straight_duration_s);
  EXPECT_TRUE(FineValid(s, r.waypoints));
}

}  // namespace
}  // namespace cellplan::path
