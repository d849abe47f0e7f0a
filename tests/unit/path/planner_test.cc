// The planner pipeline on synthetic joint spaces whose free space we control exactly.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <span>

#include "common/motion/motion_time.h"
#include "common/status/status.h"
#include "services/path/lib/dense_validator.h"
#include "services/path/lib/roadmap.h"
#include "services/path/lib/segment_planner.h"
#include "services/path/lib/smoothing.h"
#include "services/path/lib/time_parameterization.h"

namespace cellplan::path {
namespace {

using Clock = std::chrono::steady_clock;

// A wall across q0 in [-0.3, 0.3] with a gap only where q1 > 1.5.
PlanningSpace WallSpace() {
  PlanningSpace s;
  s.lower = Joints::Constant(-M_PI);
  s.upper = Joints::Constant(M_PI);
  s.v_max = Joints::Constant(M_PI);
  s.a_max = Joints::Constant(2 * M_PI);
  s.check = [](const Joints& q) {
    if (std::abs(q[0]) < 0.3 && q[1] < 1.5) return StateCheck{false, "upper_arm", "wall"};
    return StateCheck{};
  };
  return s;
}

Joints J(double a, double b, double c = 0, double d = 0, double e = 0, double f = 0) {
  Joints q;
  q << a, b, c, d, e, f;
  return q;
}

// Our own re-check, finer than the planner's: 0.1 deg steps along every segment.
bool FineValid(const PlanningSpace& s, const std::vector<Joints>& path) {
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double span = (path[i + 1] - path[i]).cwiseAbs().maxCoeff();
    const int n = std::max(1, static_cast<int>(std::ceil(span / (0.1 * M_PI / 180))));
    for (int k = 0; k <= n; ++k) {
      if (!s.IsValid(path[i] + (path[i + 1] - path[i]) * (double(k) / n))) return false;
    }
  }
  return true;
}

void ExpectTrajectoryOk(const PlanningSpace& s, const SegmentResult& r, const Joints& start,
                        const Joints& goal) {
  ASSERT_GE(r.waypoints.size(), 2u);
  EXPECT_EQ(r.waypoints.front(), start);
  EXPECT_EQ(r.waypoints.back(), goal);
  EXPECT_TRUE(FineValid(s, r.waypoints));
  const auto& pts = r.trajectory.points;
  ASSERT_GE(pts.size(), 2u);
  EXPECT_EQ(pts.front().q, start);
  EXPECT_EQ(pts.back().q, goal);
  EXPECT_DOUBLE_EQ(pts.front().t, 0.0);
  EXPECT_NEAR(pts.back().t, r.trajectory.duration, 1e-12);
  std::vector<Joints> timed;
  for (size_t i = 0; i < pts.size(); ++i) {
    timed.push_back(pts[i].q);
    for (int j = 0; j < kDof; ++j) {
      EXPECT_LE(std::abs(pts[i].qd[j]), s.v_max[j] * (1 + 1e-9)) << "point " << i;
      EXPECT_LE(std::abs(pts[i].qdd[j]), s.a_max[j] * (1 + 1e-9)) << "point " << i;
    }
    if (i > 0) {
      const double dt = pts[i].t - pts[i - 1].t;
      ASSERT_GT(dt, 0);
      // Finite differences agree with the limits too (not just the reported velocities).
      const Joints v = (pts[i].q - pts[i - 1].q) / dt;
      for (int j = 0; j < kDof; ++j) EXPECT_LE(std::abs(v[j]), s.v_max[j] * 1.001);
    }
  }
  // The timed curve itself (blends cut corners) is collision-free.
  EXPECT_TRUE(FineValid(s, timed));
  EXPECT_GE(r.trajectory.duration, r.straight_duration_s - 1e-9);
}

TEST(DenseValidator, StepsAreAtMostHalfADegree) {
  PlanningSpace s = WallSpace();
  const Joints a = J(-1, 0, 0.3), b = J(1, 0.2, -2);
  std::vector<double> t = DenseSamples(s, a, b);
  t.insert(t.begin(), 0.0);
  t.push_back(1.0);
  for (size_t i = 1; i < t.size(); ++i) {
    EXPECT_LE(((b - a) * (t[i] - t[i - 1])).cwiseAbs().maxCoeff(), 0.5 * M_PI / 180 + 1e-12);
  }
  EXPECT_FALSE(CheckMotion(s, a, b).valid);
  EXPECT_EQ(CheckMotion(s, a, b).failure.body_b, "wall");
}

TEST(DenseValidator, TcpStepBoundRefines) {
  PlanningSpace s = WallSpace();
  s.tcp = [](const Joints& q) { return Eigen::Vector3d(10 * q[0], 0, 0); };  // 10 m lever
  const Joints a = J(1, 2), b = J(1.1, 2);
  std::vector<double> t = DenseSamples(s, a, b);
  t.insert(t.begin(), 0.0);
  t.push_back(1.0);
  for (size_t i = 1; i < t.size(); ++i) EXPECT_LE(10 * 0.1 * (t[i] - t[i - 1]), 0.005 + 1e-9);
}

TEST(DenseValidator, TcpStepsStayWithinTheBoundOnACurvedTcpPath) {
  // A planar two-link arm, 0.6 m + 0.5 m: the TCP moves on a curve, fastest when stretched out.
  PlanningSpace s = WallSpace();
  s.tcp = [](const Joints& q) {
    return Eigen::Vector3d(0.6 * std::cos(q[0]) + 0.5 * std::cos(q[0] + q[1]),
                           0.6 * std::sin(q[0]) + 0.5 * std::sin(q[0] + q[1]), 0);
  };
  for (const auto& [a, b] : std::vector<std::pair<Joints, Joints>>{
           {J(-2.5, 0.1), J(2.0, -2.9)}, {J(0, 0), J(0.3, 0)}, {J(1, -1), J(-1, 3)}}) {
    std::vector<double> t = DenseSamples(s, a, b);
    t.insert(t.begin(), 0.0);
    t.push_back(1.0);
    for (size_t i = 1; i < t.size(); ++i) {
      const Joints p = a + t[i - 1] * (b - a), q = a + t[i] * (b - a);
      EXPECT_LE((s.tcp(q) - s.tcp(p)).norm(), 0.005);
      EXPECT_LE((q - p).cwiseAbs().maxCoeff(), 0.5 * M_PI / 180 + 1e-12);
    }
  }
}

TEST(SegmentPlanner, DirectWhenStraightSegmentIsFree) {
  PlanningSpace s = WallSpace();
  SegmentRequest req;
  req.start = J(0.5, 0, 1);
  req.goal = J(2.0, -1, 0.2, 0.4);
  const SegmentResult r = PlanOneSegment(s, nullptr, req);
  EXPECT_EQ(r.planner, "direct");
  EXPECT_EQ(r.waypoints.size(), 2u);
  ExpectTrajectoryOk(s, r, req.start, req.goal);
  // A straight move is the synchronised trapezoid: exactly the straight-move time.
  EXPECT_NEAR(r.trajectory.duration, r.straight_duration_s, 1e-9);
}

class WallRoadmap : public ::testing::Test {
 protected:
  void SetUp() override {
    space_ = WallSpace();
    options_.num_nodes = 300;
    options_.seed = 7;
    options_.seeds = {J(0, 2.0), J(-0.6, 1.8), J(0.6, 1.8)};
    roadmap_ = Roadmap::Sample(space_, options_);
    ASSERT_TRUE(roadmap_);
  }
  PlanningSpace space_;
  RoadmapOptions options_;
  std::unique_ptr<Roadmap> roadmap_;
};

TEST_F(WallRoadmap, RoadmapAnswersThroughTheGapAndTheResultIsValid) {
  SegmentRequest req;
  req.start = J(-1.2, 0, 0.5, 0, 0, 0);
  req.goal = J(1.2, 0, -0.5, 0.3, 0, 0);
  req.seed = 3;
  const SegmentResult r = PlanOneSegment(space_, roadmap_.get(), req);
  EXPECT_EQ(r.planner, "roadmap") << r.tried;
  ExpectTrajectoryOk(space_, r, req.start, req.goal);
  EXPECT_NE(r.tried.find("direct:blocked(upper_arm/wall)"), std::string::npos) << r.tried;
  // Every waypoint past the wall had to go over it.
  bool crossed_high = false;
  for (const Joints& q : r.waypoints) crossed_high |= std::abs(q[0]) < 0.3 && q[1] >= 1.5;
  for (size_t i = 0; i + 1 < r.waypoints.size(); ++i) {
    crossed_high |= (r.waypoints[i][0] < -0.3 && r.waypoints[i + 1][0] > 0.3);
  }
  EXPECT_TRUE(crossed_high);
}

TEST_F(WallRoadmap, SaveLoadRoundTripGivesTheSameAnswers) {
  roadmap_->ValidateAllEdges(space_);
  const std::string file = ::testing::TempDir() + "/rm_roundtrip.bin";
  const RoadmapKey key{"abc123", "empty", options_.Fingerprint()};
  std::string why;
  ASSERT_TRUE(roadmap_->Save(file, key, &why)) << why;
  auto loaded = Roadmap::Load(file, key, options_, &why);
  ASSERT_TRUE(loaded) << why;
  EXPECT_EQ(loaded->nodes(), roadmap_->nodes());
  EXPECT_EQ(loaded->Stats().edges, roadmap_->Stats().edges);
  EXPECT_EQ(loaded->Stats().components, roadmap_->Stats().components);
  const auto far = Clock::now() + std::chrono::seconds(10);
  const std::vector<std::pair<Joints, Joints>> queries = {
      {J(-1.2, 0), J(1.2, 0)}, {J(-2, -1, 1), J(2, 1, -1, 1)}, {J(-0.5, 0.5, 2), J(1, -2)}};
  for (const auto& [a, b] : queries) {
    const auto r1 = roadmap_->Query(space_, a, b, far);
    const auto r2 = loaded->Query(space_, a, b, far);
    EXPECT_EQ(r1.status, r2.status);
    EXPECT_EQ(r1.path, r2.path);
  }
  std::filesystem::remove(file);
}

TEST_F(WallRoadmap, CorruptOrStaleFileIsRejected) {
  const std::string file = ::testing::TempDir() + "/rm_corrupt.bin";
  const RoadmapKey key{"abc123", "empty", options_.Fingerprint()};
  std::string why;
  ASSERT_TRUE(roadmap_->Save(file, key, &why));
  EXPECT_FALSE(Roadmap::Load(file, RoadmapKey{"other", "empty", key.options_fingerprint}, options_, &why));
  EXPECT_NE(why.find("stale"), std::string::npos) << why;
  EXPECT_FALSE(Roadmap::Load(file, RoadmapKey{"abc123", "holding:box", key.options_fingerprint}, options_, &why));
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    char c = 0;
    f.read(&c, 1);
    f.seekp(200);
    c ^= 0x5a;
    f.write(&c, 1);
  }
  EXPECT_FALSE(Roadmap::Load(file, key, options_, &why));
  EXPECT_NE(why.find("corrupt"), std::string::npos) << why;
  std::filesystem::resize_file(file, 10);
  EXPECT_FALSE(Roadmap::Load(file, key, options_, &why));
  std::filesystem::remove(file);
}

// A wall across q0 in [-0.3, 0.3] with no gap: two separate halves of the free space.
PlanningSpace SplitSpace() {
  PlanningSpace s = WallSpace();
  s.check = [](const Joints& q) {
    return std::abs(q[0]) < 0.3 ? StateCheck{false, "upper_arm", "wall"} : StateCheck{};
  };
  return s;
}

// Phase 1 only: edges unchecked.
std::unique_ptr<Roadmap> SplitRoadmap(const PlanningSpace& s) {
  RoadmapOptions o;
  o.num_nodes = 300;
  o.seed = 3;
  return Roadmap::Sample(s, o);
}

TEST(RoadmapLocate, HalvesOfASplitSpaceAreDifferentComponentsOnceEveryEdgeIsChecked) {
  const PlanningSpace s = SplitSpace();
  auto rm = SplitRoadmap(s);
  ASSERT_TRUE(rm);
  EXPECT_FALSE(rm->Complete());
  EXPECT_EQ(rm->Locate(s, J(-1.5, 0)).status, LocateStatus::kNotComplete);
  ASSERT_TRUE(rm->ValidateAllEdges(s));
  ASSERT_TRUE(rm->Complete());
  const RoadmapLocation left = rm->Locate(s, J(-1.5, 0));
  const RoadmapLocation left2 = rm->Locate(s, J(-2.5, 1, 1, -1));
  const RoadmapLocation right = rm->Locate(s, J(1.5, 0));
  ASSERT_EQ(left.status, LocateStatus::kLocated);
  ASSERT_EQ(left2.status, LocateStatus::kLocated);
  ASSERT_EQ(right.status, LocateStatus::kLocated);
  EXPECT_EQ(left.component, left2.component);
  EXPECT_NE(left.component, right.component);
  EXPECT_GE(left.component_size, 50u);
  EXPECT_GE(right.component_size, 50u);
  // Ids go by size: 1 is the largest.
  EXPECT_EQ(std::min(left.component, right.component), 1u);
  EXPECT_EQ(rm->ComponentCount(), rm->Stats().components);
}

TEST_F(WallRoadmap, BothSidesOfAWallWithAGapAreOneComponentAndLabelsSurviveSaveLoad) {
  ASSERT_TRUE(roadmap_->ValidateAllEdges(space_));
  const RoadmapLocation a = roadmap_->Locate(space_, J(-1.2, 0, 0.5));
  const RoadmapLocation b = roadmap_->Locate(space_, J(1.2, 0, -0.5, 0.3));
  ASSERT_EQ(a.status, LocateStatus::kLocated);
  ASSERT_EQ(b.status, LocateStatus::kLocated);
  EXPECT_EQ(a.component, b.component);
  const std::string file = ::testing::TempDir() + "/rm_labels.bin";
  const RoadmapKey key{"abc123", "empty", options_.Fingerprint()};
  std::string why;
  ASSERT_TRUE(roadmap_->Save(file, key, &why)) << why;
  auto loaded = Roadmap::Load(file, key, options_, &why);
  ASSERT_TRUE(loaded) << why;
  ASSERT_TRUE(loaded->Complete());
  EXPECT_EQ(loaded->Locate(space_, J(-1.2, 0, 0.5)).component, a.component);
  std::filesystem::remove(file);
}

TEST(SegmentPlanner, CompleteRoadmapWithoutAPathEndsEarlyAndSaysSo) {
  const PlanningSpace s = SplitSpace();
  auto rm = SplitRoadmap(s);
  ASSERT_TRUE(rm && rm->ValidateAllEdges(s));
  SegmentRequest req;
  req.start = J(-1.2, 0);
  req.goal = J(1.2, 0);
  req.time_budget_ms = 60000;  // never reached: the fallback gets disconnected_fallback_ms
  req.disconnected_fallback_ms = 50;
  const SegmentResult r = PlanOneSegment(s, rm.get(), req);
  EXPECT_EQ(r.outcome, SegmentOutcome::kDisconnected);
  EXPECT_TRUE(r.waypoints.empty());
  EXPECT_NE(r.detail.find("complete roadmap has none"), std::string::npos) << r.detail;
  EXPECT_NE(r.detail.find("in 50 ms"), std::string::npos) << r.detail;
  EXPECT_NE(r.detail.find("roadmap:disconnected"), std::string::npos);
  EXPECT_LT(r.plan_ms, 5000);  // not the 60 s budget
}

TEST(SegmentPlanner, GoalThatLinksToNoRoadmapNodeKeepsTheWholeBudget) {
  // The goal sits in a closed pocket, so no roadmap node reaches it by a straight move: the
  // complete roadmap says nothing about it, and RRTConnect is not cut short.
  PlanningSpace s = WallSpace();
  s.check = [](const Joints& q) {
    const double r = (q - J(2, 2, 2, 2, 2, 2)).cwiseAbs().maxCoeff();
    return r > 0.3 && r < 0.6 ? StateCheck{false, "wrist_1", "cage"} : StateCheck{};
  };
  RoadmapOptions o;
  o.num_nodes = 200;
  o.gaussian_fraction = 0;  // obstacle-surface sampling would put nodes inside the pocket too
  auto rm = Roadmap::Sample(s, o);
  ASSERT_TRUE(rm && rm->ValidateAllEdges(s));
  for (const Joints& n : rm->nodes()) ASSERT_GT((n - J(2, 2, 2, 2, 2, 2)).cwiseAbs().maxCoeff(), 0.3);
  SegmentRequest req;
  req.start = J(0, 0);
  req.goal = J(2, 2, 2, 2, 2, 2);
  req.time_budget_ms = 150;
  req.disconnected_fallback_ms = 1;
  const SegmentResult r = PlanOneSegment(s, rm.get(), req);
  EXPECT_EQ(r.outcome, SegmentOutcome::kNoPathInBudget);
  EXPECT_NE(r.detail.find("no path within 150 ms"), std::string::npos) << r.detail;
  EXPECT_NE(r.detail.find("roadmap:unlinked"), std::string::npos) << r.detail;
}

TEST(SegmentPlanner, FallsBackToRrtConnectWhenRoadmapCannotConnect) {
  PlanningSpace s = WallSpace();
  RoadmapOptions o;
  o.num_nodes = 4;  // far too few to get over the wall
  o.k_neighbors = 2;
  o.query_neighbors = 2;
  auto rm = Roadmap::Sample(s, o);
  SegmentRequest req;
  req.start = J(-1.2, 0);
  req.goal = J(1.2, 0);
  req.seed = 11;
  const SegmentResult r = PlanOneSegment(s, rm.get(), req);
  EXPECT_EQ(r.planner, "rrtconnect") << r.tried;
  EXPECT_NE(r.tried.find("roadmap:disconnected"), std::string::npos) << r.tried;
  ExpectTrajectoryOk(s, r, req.start, req.goal);
}

TEST(SegmentPlanner, DeterministicForAGivenSeed) {
  PlanningSpace s = WallSpace();
  SegmentRequest req;
  req.start = J(-1.2, 0, 0.4);
  req.goal = J(1.2, 0.3, -0.2);
  req.seed = 5;
  const SegmentResult a = PlanOneSegment(s, nullptr, req);
  const SegmentResult b = PlanOneSegment(s, nullptr, req);
  EXPECT_EQ(a.planner, "rrtconnect");
  EXPECT_EQ(a.raw_path, b.raw_path);
  EXPECT_EQ(a.waypoints, b.waypoints);
}

TEST(SegmentPlanner, EndInCollisionIsStartOrGoalInvalidNamingTheBodies) {
  PlanningSpace s = WallSpace();
  SegmentRequest req;
  req.start = J(-1, 0);
  req.goal = J(0, 0);
  req.field = "segments[4]";
  const SegmentResult r = PlanOneSegment(s, nullptr, req);
  EXPECT_EQ(r.outcome, SegmentOutcome::kStartOrGoalInvalid);
  EXPECT_EQ(r.field, "segments[4].goal");
  EXPECT_NE(r.detail.find("goal"), std::string::npos);
  EXPECT_NE(r.detail.find("upper_arm"), std::string::npos);
  EXPECT_NE(r.detail.find("wall"), std::string::npos);
}

TEST(SegmentPlanner, OutsideLimitsIsInvalidArgumentWithField) {
  PlanningSpace s = WallSpace();
  SegmentRequest req;
  req.start = J(-1, 0, 4.0);
  req.goal = J(1, 2);
  try {
    PlanOneSegment(s, nullptr, req);
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field, "segment.start.q[2]");
  }
}

TEST(SegmentPlanner, UnreachableGoalIsNoPathInBudgetSayingWhatWasTried) {
  // The goal sits in a closed pocket: free inside, walled off all around.
  PlanningSpace s = WallSpace();
  s.check = [](const Joints& q) {
    const double r = (q - J(2, 2, 2, 2, 2, 2)).cwiseAbs().maxCoeff();
    return r > 0.3 && r < 0.6 ? StateCheck{false, "wrist_1", "cage"} : StateCheck{};
  };
  SegmentRequest req;
  req.start = J(0, 0);
  req.goal = J(2, 2, 2, 2, 2, 2);
  req.time_budget_ms = 150;
  const SegmentResult r = PlanOneSegment(s, nullptr, req);
  EXPECT_EQ(r.outcome, SegmentOutcome::kNoPathInBudget);
  EXPECT_NE(r.detail.find("direct:blocked"), std::string::npos) << r.detail;
  EXPECT_NE(r.detail.find("rrtconnect:timeout"), std::string::npos);
}

TEST(Smoothing, ShortensAndStaysValid) {
  PlanningSpace s = WallSpace();
  const std::vector<Joints> zigzag = {J(-1.2, 0), J(-1, 1), J(-0.8, 2.2), J(-0.2, 1.6), J(0, 2.5),
                                      J(0.5, 1.7), J(0.9, 2.4), J(1.2, 0)};
  ASSERT_TRUE(FineValid(s, zigzag));
  SmoothingOptions o;
  o.budget_ms = 1000;
  const auto out = SmoothPath(s, zigzag, o);
  EXPECT_LT(PathCost(s, out), PathCost(s, zigzag));
  EXPECT_LT(out.size(), zigzag.size());
  EXPECT_EQ(out.front(), zigzag.front());
  EXPECT_EQ(out.back(), zigzag.back());
  EXPECT_TRUE(FineValid(s, out));
}

TEST(Smoothing, TimeAwarePassNeverLengthensTheTimedPath) {
  PlanningSpace s = WallSpace();
  const std::vector<Joints> zigzag = {J(-1.2, 0), J(-1, 1), J(-0.8, 2.2), J(-0.2, 1.6), J(0, 2.5),
                                      J(0.5, 1.7), J(0.9, 2.4), J(1.2, 0)};
  SmoothingOptions o;
  o.budget_ms = 1000;
  o.minimise_duration = false;
  const auto by_length = SmoothPath(s, zigzag, o);
  o.minimise_duration = true;
  const auto by_time = SmoothPath(s, zigzag, o);
  EXPECT_TRUE(FineValid(s, by_time));
  EXPECT_LE(TimeParameterize(s, by_time).duration, TimeParameterize(s, by_length).duration + 1e-9);
  EXPECT_LT(TimeParameterize(s, by_time).duration, TimeParameterize(s, zigzag).duration);
}

TEST(Timing, BlendedDurationMatchesTheUncheckedTrajectory) {
  PlanningSpace s = WallSpace();
  const std::vector<Joints> path = {J(-1.2, 0), J(-0.2, 1.6), J(0.9, 2.4), J(1.2, 0)};
  TimingOptions o;
  o.check_blends = false;
  EXPECT_NEAR(BlendedDuration(s, path), TimeParameterize(s, path, o).duration, 1e-12);
  o.blend = false;
  EXPECT_LT(BlendedDuration(s, path), TimeParameterize(s, path, o).duration);
}

TEST(Timing, BlendingBeatsStoppingAndRespectsLimits) {
  PlanningSpace s = WallSpace();
  s.check = [](const Joints&) { return StateCheck{}; };
  s.v_max << 3.1, 3.1, 3.1, 6.2, 6.2, 6.2;
  s.a_max << 2, 2, 3, 8, 8, 8;
  const std::vector<Joints> path = {J(0, 0), J(1, 0.5, 0.2), J(1.5, 1.5, -0.5, 1), J(0.2, 2, 0, 2)};
  TimingOptions stop;
  stop.blend = false;
  const Trajectory ts = TimeParameterize(s, path, stop);
  const Trajectory tb = TimeParameterize(s, path);
  EXPECT_EQ(tb.blends, 2);
  EXPECT_EQ(ts.stops, 2);
  EXPECT_LT(tb.duration, ts.duration);
  // Stopping at every waypoint is the chain of single straight moves; each is at least the
  // joint-wise straight-move time (equal when the limiting joint is the same for v and a).
  double stop_sum = 0, move_time_sum = 0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    stop_sum += TimeParameterize(s, {path[i], path[i + 1]}).duration;
    move_time_sum += motion::MoveTime(std::span<const double>(path[i].data(), 6),
                                      std::span<const double>(path[i + 1].data(), 6),
                                      std::span<const double>(s.v_max.data(), 6),
                                      std::span<const double>(s.a_max.data(), 6));
  }
  EXPECT_NEAR(ts.duration, stop_sum, 0.002 * stop_sum);
  EXPECT_GE(stop_sum, move_time_sum - 1e-9);
  for (const Trajectory* t : {&ts, &tb}) {
    for (size_t i = 1; i < t->points.size(); ++i) {
      const auto& p = t->points[i];
      const auto& q = t->points[i - 1];
      for (int j = 0; j < kDof; ++j) {
        EXPECT_LE(std::abs(p.qd[j]), s.v_max[j] + 1e-9);
        EXPECT_LE(std::abs(p.qdd[j]), s.a_max[j] + 1e-9);
        // Velocity is continuous: its change over one sample is bounded by a_max * dt.
        EXPECT_LE(std::abs(p.qd[j] - q.qd[j]), s.a_max[j] * (p.t - q.t) + 1e-9);
      }
    }
    EXPECT_EQ(t->points.back().q, path.back());
  }
}

TEST(Timing, BlendThatWouldCollideBecomesAStop) {
  PlanningSpace s = WallSpace();
  // Corner at (1, 0): the blend cuts into the forbidden quarter q0 < 1, q1 < 1 except the axes.
  s.check = [](const Joints& q) {
    const bool bad = q[0] < 0.999 && q[1] > 1e-3 && q[1] < 0.999;
    return bad ? StateCheck{false, "a", "b"} : StateCheck{};
  };
  const std::vector<Joints> path = {J(0, 0), J(1, 0), J(1, 1)};
  const Trajectory t = TimeParameterize(s, path);
  EXPECT_EQ(t.stops, 1);
  EXPECT_EQ(t.blends, 0);
  for (const auto& p : t.points) EXPECT_TRUE(s.IsValid(p.q)) << p.q.transpose();
}

}  // namespace
}  // namespace cellplan::path
