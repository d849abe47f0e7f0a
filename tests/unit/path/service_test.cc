// PathService on the demo cell: real collision model, small roadmaps, a temporary cache folder.
#include <gtest/gtest.h>

#include <span>

#include <filesystem>
#include <fstream>

#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/motion/motion_time.h"
#include "services/path/lib/path_service.h"
#include "services/path/lib/query_world.h"
#include "tests/unit/path/demo_util.h"

namespace cellplan::path {
namespace {

namespace fs = std::filesystem;
using kinematics::Joints;

class DemoCell : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = testing::LoadDemoCell();
    robot_ = kinematics::RobotFromProto(file_.robot);
    cell_ = collision::CellFromProto(file_.cell);
    model_ = collision::CollisionModelFromProto(file_.robot, file_.cell);
    dir_ = fs::path(::testing::TempDir()) / ("path_cache_" + std::to_string(::getpid()) + "_" +
                                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    options_.cache_dir = dir_.string();
    options_.roadmap.num_nodes = 150;
    options_.roadmap.k_neighbors = 8;
    options_.max_task_seeds = 100;
    grasp_ = *testing::TopDownConfig(robot_, *model_, 0.40, -0.30, 0.04, 0.3, "", testing::Home());
    put_ = *testing::TopDownConfig(robot_, *model_, 0.45, 0.325, 0.06, 0.0, "box", grasp_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  v1::PlanSegmentRequest Request(const Joints& a, const Joints& b, const std::string& holding) {
    v1::PlanSegmentRequest req;
    *req.mutable_robot() = file_.robot;
    *req.mutable_cell() = file_.cell;
    kinematics::JointsToProto(a, req.mutable_segment()->mutable_start());
    kinematics::JointsToProto(b, req.mutable_segment()->mutable_goal());
    req.mutable_segment()->set_holding(holding);
    req.mutable_options()->set_seed(42);
    return req;
  }

  // Independent of the planner's search: 0.2 deg steps along the waypoints and along the timed
  // samples, in the segment's world (QueryWorld: the contact zone at the rest poses, issue #15).
  void ExpectValid(const v1::Segment& s, const Joints& a, const Joints& b, const std::string& holding) {
    v1::SegmentSpec spec;
    spec.set_holding(holding);
    const QueryWorld world(*model_, spec, a, b, "segment");
    ASSERT_GE(s.waypoints_size(), 2);
    std::vector<Joints> wp, timed;
    for (const auto& w : s.waypoints()) wp.push_back(kinematics::JointsFromProto(w, "w"));
    EXPECT_EQ(wp.front(), a);
    EXPECT_EQ(wp.back(), b);
    for (const auto& p : s.points()) {
      v1::JointConfig jc;
      *jc.mutable_q() = p.q();
      timed.push_back(kinematics::JointsFromProto(jc, "p"));
      for (int j = 0; j < 6; ++j) {
        EXPECT_LE(std::abs(p.qd(j)), robot_.v_max[j] * (1 + 1e-9));
        EXPECT_LE(std::abs(p.qdd(j)), robot_.a_max[j] * (1 + 1e-9));
      }
    }
    EXPECT_EQ(timed.front(), a);
    EXPECT_EQ(timed.back(), b);
    for (const auto* path : {&wp, &timed}) {
      for (size_t i = 0; i + 1 < path->size(); ++i) {
        const Joints& p = (*path)[i];
        const Joints& q = (*path)[i + 1];
        const int n = std::max(1, int(std::ceil((q - p).cwiseAbs().maxCoeff() / (0.2 * M_PI / 180))));
        for (int k = 0; k <= n; ++k) {
          const StateCheck r = world.Check(p + (q - p) * (double(k) / n));
          ASSERT_TRUE(r.valid) << r.body_a << " / " << r.body_b << " segment " << i;
        }
      }
    }
    EXPECT_GE(s.duration_s(), s.straight_duration_s() - 1e-9);
  }

  // A configuration with the TCP inside the post (its top is at z = 0.35): in collision.
  Joints InsidePost() const {
    Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
    tcp.translation() = Eigen::Vector3d(0.45, 0.02, 0.15);
    tcp.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const auto sols = kinematics::SolveIk(robot_, tcp).solutions;
    return sols.empty() ? Joints::Zero() : sols.front().q;
  }

  config::CellFile file_;
  kinematics::RobotModel robot_;
  collision::CellModel cell_;
  std::unique_ptr<collision::CollisionModel> model_;
  fs::path dir_;
  PathServiceOptions options_;
  Joints grasp_, put_;
};

TEST_F(DemoCell, PlansTaskSegmentsThatAreValid) {
  PathService svc(options_);
  ASSERT_TRUE(svc.WaitUntilBuilt(file_.robot, file_.cell, "holding:box", std::chrono::seconds(60)));
  ASSERT_TRUE(svc.WaitUntilBuilt(file_.robot, file_.cell, "empty", std::chrono::seconds(60)));
  // A task's transfers (issue #15): to the approach start 5 cm above the grasp, and from the
  // retreat end 5 cm above it to the approach start 5 cm above the put-down, clear of any support.
  const Joints over_grasp =
      *testing::TopDownConfig(robot_, *model_, 0.40, -0.30, 0.09, 0.3, "", grasp_);
  const Joints over_put = *testing::TopDownConfig(robot_, *model_, 0.45, 0.325, 0.11, 0.0, "box", put_);
  const auto a = svc.PlanSegment(Request(testing::Home(), over_grasp, ""));
  ExpectValid(a.segment(), testing::Home(), over_grasp, "");
  const auto b = svc.PlanSegment(Request(over_grasp, over_put, "box"));
  ExpectValid(b.segment(), over_grasp, over_put, "box");
  EXPECT_FALSE(b.segment().stats().tried().empty());
}

TEST_F(DemoCell, CacheIsReusedAndACorruptFileIsRebuilt) {
  v1::RoadmapStatusRequest sreq;
  *sreq.mutable_robot() = file_.robot;
  *sreq.mutable_cell() = file_.cell;
  v1::PlanSegmentResponse first;
  std::string cache_file;
  {
    PathService svc(options_);
    ASSERT_TRUE(svc.WaitUntilBuilt(file_.robot, file_.cell, "empty", std::chrono::seconds(60)));
    first = svc.PlanSegment(Request(grasp_, testing::Home(), ""));
    const auto st = svc.RoadmapStatus(sreq);
    ASSERT_GE(st.roadmaps_size(), 2);
    EXPECT_EQ(st.roadmaps(0).context(), "empty");
    EXPECT_TRUE(st.roadmaps(0).built());
    EXPECT_FALSE(st.roadmaps(0).loaded_from_cache());
    EXPECT_GT(st.roadmaps(0).nodes(), 100u);
    cache_file = st.roadmaps(0).cache_file();
    EXPECT_TRUE(fs::exists(cache_file));
  }
  {
    PathService svc(options_);
    ASSERT_TRUE(svc.WaitUntilBuilt(file_.robot, file_.cell, "empty", std::chrono::seconds(60)));
    const auto st = svc.RoadmapStatus(sreq);
    EXPECT_TRUE(st.roadmaps(0).loaded_from_cache());
    const auto again = svc.PlanSegment(Request(grasp_, testing::Home(), ""));
    EXPECT_EQ(again.segment().planner(), first.segment().planner());
    ASSERT_EQ(again.segment().waypoints_size(), first.segment().waypoints_size());
    for (int i = 0; i < again.segment().waypoints_size(); ++i) {
      for (int j = 0; j < 6; ++j) {
        EXPECT_EQ(again.segment().waypoints(i).q(j), first.segment().waypoints(i).q(j));
      }
    }
  }
  {
    std::fstream f(cache_file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(300);
    f.write("garbage!", 8);
  }
  {
    PathService svc(options_);
    ASSERT_TRUE(svc.WaitUntilBuilt(file_.robot, file_.cell, "empty", std::chrono::seconds(60)));
    const auto st = svc.RoadmapStatus(sreq);
    EXPECT_TRUE(st.roadmaps(0).built());
    EXPECT_FALSE(st.roadmaps(0).loaded_from_cache());
  }
  PathService svc(options_);  // the rebuilt file is good again
  ASSERT_TRUE(svc.WaitUntilBuilt(file_.robot, file_.cell, "empty", std::chrono::seconds(60)));
  EXPECT_TRUE(svc.RoadmapStatus(sreq).roadmaps(0).loaded_from_cache());
}

TEST_F(DemoCell, BadInputIsReportedAndStreamingTagsEachSegment) {
  PathService svc(options_);
  // Goal inside the post: the outcome SEGMENT_START_OR_GOAL_INVALID naming the goal and the bodies.
  const Joints blocked = InsidePost();
  ASSERT_TRUE(model_->Check(blocked, "").in_collision);
  const v1::PlanSegmentResponse invalid = svc.PlanSegment(Request(testing::Home(), blocked, ""));
  EXPECT_EQ(invalid.outcome(), v1::SEGMENT_START_OR_GOAL_INVALID);
  EXPECT_EQ(invalid.field(), "segment.goal");
  EXPECT_NE(invalid.detail().find("in collision"), std::string::npos) << invalid.detail();
  EXPECT_FALSE(invalid.has_segment());
  auto req = Request(testing::Home(), grasp_, "");
  req.mutable_segment()->mutable_goal()->add_q(0.0);
  try {
    svc.PlanSegment(req);
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field.rfind("segment.goal", 0), 0u) << e.status().field;
  }
  // A present workpiece without a pose is bad input naming it, never planned as if absent.
  req = Request(testing::Home(), grasp_, "");
  auto* piece = req.mutable_segment()->add_present();
  piece->set_id("wp1");
  piece->set_type("box");
  try {
    svc.PlanSegment(req);
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field, "segment.present[0].pose");
  }
  v1::PlanSegmentsRequest batch;
  *batch.mutable_robot() = file_.robot;
  *batch.mutable_cell() = file_.cell;
  const std::vector<std::tuple<Joints, Joints, std::string>> specs = {
      {testing::Home(), grasp_, ""}, {grasp_, put_, "box"}, {put_, blocked, ""}, {put_, testing::Home(), ""}};
  for (size_t i = 0; i < specs.size(); ++i) {
    auto* s = batch.add_segments();
    s->set_index(static_cast<uint32_t>(10 + i));
    kinematics::JointsToProto(std::get<0>(specs[i]), s->mutable_start());
    kinematics::JointsToProto(std::get<1>(specs[i]), s->mutable_goal());
    s->set_holding(std::get<2>(specs[i]));
  }
  std::map<uint32_t, v1::PlanSegmentsItem> items;
  svc.PlanSegments(batch, [&](const v1::PlanSegmentsItem& it) { items[it.index()] = it; });
  ASSERT_EQ(items.size(), 4u);
  EXPECT_TRUE(items[10].ok());
  EXPECT_TRUE(items[11].ok());
  EXPECT_FALSE(items[12].ok());
  EXPECT_EQ(items[12].outcome(), v1::SEGMENT_START_OR_GOAL_INVALID);
  EXPECT_EQ(items[12].error_code(), 0u);
  EXPECT_NE(items[12].error_message().find("goal configuration is in collision"), std::string::npos);
  EXPECT_TRUE(items[13].ok());
  EXPECT_EQ(items[13].outcome(), v1::SEGMENT_PLANNED);
  ExpectValid(items[11].segment(), grasp_, put_, "box");
}

TEST_F(DemoCell, LocateConfigsAnswersPerConfigAndNamesBadFields) {
  // The real UR5's carry roadmap needs more nodes than the fixture's 150 to join the grasp and
  // the put-down (150: 40 components, the two apart; 200: one component holds both).
  options_.roadmap.num_nodes = 200;
  PathService svc(options_);
  v1::LocateConfigsRequest req;
  *req.mutable_robot() = file_.robot;
  *req.mutable_cell() = file_.cell;
  req.set_holding("box");
  kinematics::JointsToProto(grasp_, req.add_configs());
  kinematics::JointsToProto(put_, req.add_configs());
  kinematics::JointsToProto(InsidePost(), req.add_configs());
  ASSERT_TRUE(svc.WaitUntilBuilt(file_.robot, file_.cell, "holding:box", std::chrono::seconds(60)));
  const v1::LocateConfigsResponse r = svc.LocateConfigs(req);
  ASSERT_TRUE(r.roadmap_complete());
  ASSERT_EQ(r.locations_size(), 3);
  // The carry move grasp -> put is plannable, and at 200 nodes both ends lie in one component.
  ASSERT_EQ(r.locations(0).status(), v1::LOCATION_LOCATED);
  ASSERT_EQ(r.locations(1).status(), v1::LOCATION_LOCATED);
  EXPECT_EQ(r.locations(0).component(), r.locations(1).component());
  EXPECT_GT(r.locations(0).component_size(), 0u);
  EXPECT_EQ(r.locations(2).status(), v1::LOCATION_INVALID);
  EXPECT_NE(r.locations(2).reason().find("in collision"), std::string::npos);

  auto bad = req;
  bad.mutable_configs(1)->add_q(0.0);
  try {
    svc.LocateConfigs(bad);
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field.rfind("configs[1]", 0), 0u) << e.status().field;
  }
  try {
    svc.LocateConfigs(req, std::chrono::steady_clock::now());
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kDeadlineExceeded);
    EXPECT_EQ(e.status().field, "configs");
  }
  bad = req;
  bad.set_holding("crate");
  try {
    svc.LocateConfigs(bad);
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "holding");
  }
}

TEST_F(DemoCell, EstimateMovesGivesStraightTimesWhenFreeAndRoadmapTimesAroundThePost) {
  PathService svc(options_);
  v1::EstimateMovesRequest req;
  *req.mutable_robot() = file_.robot;
  *req.mutable_cell() = file_.cell;
  req.set_holding("box");
  kinematics::JointsToProto(grasp_, req.add_configs());
  kinematics::JointsToProto(put_, req.add_configs());
  Joints lifted = grasp_;
  lifted[1] -= 0.2;  // a small free move from the grasp
  kinematics::JointsToProto(lifted, req.add_configs());
  for (auto [a, b] : std::vector<std::pair<int, int>>{{0, 1}, {1, 0}, {0, 2}, {2, 2}}) {
    auto* m = req.add_moves();
    m->set_from(a);
    m->set_to(b);
  }
  const v1::EstimateMovesResponse before = svc.EstimateMoves(req);
  ASSERT_EQ(before.estimates_size(), 4);
  ASSERT_TRUE(svc.WaitUntilBuilt(file_.robot, file_.cell, "holding:box", std::chrono::seconds(60)));
  const v1::EstimateMovesResponse r = svc.EstimateMoves(req);
  ASSERT_TRUE(r.roadmap_complete());
  ASSERT_EQ(r.estimates_size(), 4);
  auto straight = [&](const Joints& a, const Joints& b) {
    return motion::MoveTime(std::span<const double>(a.data(), 6), std::span<const double>(b.data(), 6),
                            std::span<const double>(robot_.v_max.data(), 6),
                            std::span<const double>(robot_.a_max.data(), 6));
  };
  EXPECT_EQ(r.estimates(2).source(), v1::ESTIMATE_STRAIGHT);
  EXPECT_NEAR(r.estimates(2).time_s(), straight(grasp_, lifted), 1e-12);
  EXPECT_EQ(r.estimates(3).source(), v1::ESTIMATE_STRAIGHT);
  EXPECT_EQ(r.estimates(3).time_s(), 0.0);
  // The carry move passes the post: the straight move is blocked, the roadmap goes round it.
  const v1::PlanSegmentResponse planned = svc.PlanSegment(Request(grasp_, put_, "box"));
  ASSERT_NE(planned.segment().planner(), "direct");
  for (int k : {0, 1}) {
    EXPECT_EQ(r.estimates(k).source(), v1::ESTIMATE_ROADMAP);
    EXPECT_GE(r.estimates(k).time_s(), straight(grasp_, put_) - 1e-9);
    // An estimate, not a plan: within a factor two of the executed duration (this small test
    // roadmap's detours are longer than the smoothed plan's).
    EXPECT_LT(r.estimates(k).time_s(), 2 * planned.segment().duration_s());
    EXPECT_GT(r.estimates(k).time_s(), 0.5 * planned.segment().duration_s());
  }
  auto bad = req;
  bad.mutable_moves(1)->set_to(7);
  try {
    svc.EstimateMoves(bad);
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field, "moves[1]");
  }
  bad = req;
  kinematics::JointsToProto(InsidePost(), bad.add_configs());
  try {
    svc.EstimateMoves(bad);
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "configs[3]");
    EXPECT_NE(e.status().message.find("in collision"), std::string::npos);
  }
  try {
    svc.EstimateMoves(req, std::chrono::steady_clock::now());
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kDeadlineExceeded);
  }
}

// Later calls over the same configurations reuse their links and cruise times (the improvement
// rounds send many batches), with the same answers as a service that links them again each call.
TEST_F(DemoCell, EstimateMovesKeepsLinksBetweenCallsWithTheSameAnswers) {
  PathService cached(options_);
  PathServiceOptions off = options_;
  off.estimate_cache_bytes = 0;
  PathService uncached(off);
  v1::EstimateMovesRequest req;
  *req.mutable_robot() = file_.robot;
  *req.mutable_cell() = file_.cell;
  req.set_holding("box");
  kinematics::JointsToProto(grasp_, req.add_configs());
  kinematics::JointsToProto(put_, req.add_configs());
  for (auto [a, b] : std::vector<std::pair<int, int>>{{0, 1}, {1, 0}}) {
    auto* m = req.add_moves();
    m->set_from(a);
    m->set_to(b);
  }
  for (PathService* svc : {&cached, &uncached}) {
    ASSERT_TRUE(svc->WaitUntilBuilt(file_.robot, file_.cell, "holding:box", std::chrono::seconds(60)));
  }
  const v1::EstimateMovesResponse first = cached.EstimateMoves(req);
  ASSERT_EQ(first.estimates(0).source(), v1::ESTIMATE_ROADMAP);  // blocked by the post
  const cache::LruStats links = cached.estimate_links_stats();
  EXPECT_EQ(links.entries, 2u);
  // The next batch: the same configurations in another order, one move reversed.
  v1::EstimateMovesRequest next = req;
  std::swap(*next.mutable_configs(0), *next.mutable_configs(1));
  const v1::EstimateMovesResponse again = cached.EstimateMoves(next);
  EXPECT_EQ(cached.estimate_links_stats().misses, links.misses);  // nothing linked again
  EXPECT_EQ(cached.estimate_links_stats().entries, 2u);
  EXPECT_GT(cached.estimate_links_stats().hits, links.hits);
  const v1::EstimateMovesResponse fresh = uncached.EstimateMoves(next);
  EXPECT_EQ(uncached.estimate_links_stats().entries, 0u);
  for (int k : {0, 1}) {
    EXPECT_EQ(again.estimates(k).source(), fresh.estimates(k).source());
    EXPECT_DOUBLE_EQ(again.estimates(k).time_s(), fresh.estimates(k).time_s());
    EXPECT_DOUBLE_EQ(again.estimates(k).time_s(), first.estimates(1 - k).time_s());
  }
  // Empty-handed is another context: its links are its own.
  next.set_holding("");
  ASSERT_TRUE(cached.WaitUntilBuilt(file_.robot, file_.cell, "empty", std::chrono::seconds(60)));
  ASSERT_EQ(cached.EstimateMoves(next).estimates(0).source(), v1::ESTIMATE_ROADMAP);
  EXPECT_EQ(cached.estimate_links_stats().entries, 4u);
}

// The demo cell with its post moved by `dx`: other geometry, another scene.
v1::CellModel Moved(v1::CellModel cell, double dx) {
  for (auto& o : *cell.mutable_obstacles()) {
    if (o.pose().m_size() == 16) o.mutable_pose()->set_m(3, o.pose().m(3) + dx);
  }
  return cell;
}

TEST_F(DemoCell, SceneByHashAloneIsUnknownUntilSentOnce) {
  PathService svc(options_);
  const std::string hash = config::CellContentHash(file_.robot, file_.cell);
  v1::PlanSegmentRequest by_hash = Request(testing::Home(), grasp_, "");
  by_hash.clear_robot();
  by_hash.clear_cell();
  by_hash.set_scene_hash(hash);
  v1::PlanSegmentResponse r = svc.PlanSegment(by_hash);
  EXPECT_EQ(r.scene(), v1::SCENE_UNKNOWN);
  EXPECT_EQ(r.outcome(), v1::SEGMENT_OUTCOME_UNSPECIFIED);
  EXPECT_FALSE(r.has_segment());
  v1::LocateConfigsRequest locate;
  locate.set_scene_hash(hash);
  kinematics::JointsToProto(grasp_, locate.add_configs());
  EXPECT_EQ(svc.LocateConfigs(locate).scene(), v1::SCENE_UNKNOWN);
  v1::RoadmapStatusRequest status;
  status.set_scene_hash(hash);
  EXPECT_EQ(svc.RoadmapStatus(status).scene(), v1::SCENE_UNKNOWN);
  EXPECT_EQ(svc.cell_cache().cells, 0u);  // nothing was built for them

  // Sent once (with the hash, which must match) ...
  v1::PlanSegmentRequest full = Request(testing::Home(), grasp_, "");
  full.set_scene_hash(hash);
  const v1::PlanSegmentResponse first = svc.PlanSegment(full);
  EXPECT_EQ(first.scene(), v1::SCENE_OK);
  ASSERT_EQ(first.outcome(), v1::SEGMENT_PLANNED) << first.detail();
  // ... then named by hash alone, with the same answer.
  r = svc.PlanSegment(by_hash);
  EXPECT_EQ(r.scene(), v1::SCENE_OK);
  ASSERT_EQ(r.outcome(), v1::SEGMENT_PLANNED) << r.detail();
  EXPECT_EQ(r.segment().waypoints_size(), first.segment().waypoints_size());
  EXPECT_EQ(svc.RoadmapStatus(status).cell_hash(), hash);
  EXPECT_EQ(svc.LocateConfigs(locate).locations_size(), 1);

  // A hash that is not the scene's, or not a hash at all.
  for (const std::string& wrong : {std::string("0123456789abcdef"), std::string("/etc/passwd")}) {
    full.set_scene_hash(wrong);
    try {
      svc.PlanSegment(full);
      ADD_FAILURE() << wrong;
    } catch (const StatusError& e) {
      EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
      EXPECT_EQ(e.status().field, "scene_hash");
    }
  }
}

TEST_F(DemoCell, CellsDifferingOnlyInNameAreOneScene) {
  PathService svc(options_);
  v1::RoadmapStatusRequest a;
  *a.mutable_robot() = file_.robot;
  *a.mutable_cell() = file_.cell;
  v1::RoadmapStatusRequest b = a;
  b.mutable_cell()->set_name("another name");
  EXPECT_EQ(svc.RoadmapStatus(a).cell_hash(), svc.RoadmapStatus(b).cell_hash());
  EXPECT_EQ(svc.cell_cache().cells, 1u);
}

TEST_F(DemoCell, CellCacheIsBoundedAndAnEvictedCellsBuildsStop) {
  options_.max_cells = 2;
  options_.cache_dir.clear();
  options_.roadmap.num_nodes = 20000;  // minutes to build: only a cancelled build ends soon
  PathService svc(options_);
  std::vector<std::string> hashes;
  for (int i = 0; i < 3; ++i) {
    v1::RoadmapStatusRequest req;
    *req.mutable_robot() = file_.robot;
    *req.mutable_cell() = Moved(file_.cell, 0.01 * i);
    const auto t0 = std::chrono::steady_clock::now();
    hashes.push_back(svc.RoadmapStatus(req).cell_hash());  // starts every context's build
    // The third evicts the first, whose builds stop and are joined here.
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
  }
  const CellCacheStats st = svc.cell_cache();
  EXPECT_EQ(st.cells, 2u);
  EXPECT_EQ(st.evictions, 1u);
  EXPECT_GT(st.bytes, 0u);
  v1::RoadmapStatusRequest first;
  first.set_scene_hash(hashes[0]);
  EXPECT_EQ(svc.RoadmapStatus(first).scene(), v1::SCENE_UNKNOWN);
  first.set_scene_hash(hashes[2]);
  EXPECT_EQ(svc.RoadmapStatus(first).scene(), v1::SCENE_OK);
}

TEST_F(DemoCell, CellCacheIsBoundedByBytes) {
  options_.max_cells = 100;
  options_.max_cell_bytes = 1;  // every cell is over it alone: only the newest is kept
  options_.cache_dir.clear();
  PathService svc(options_);
  for (int i = 0; i < 3; ++i) {
    v1::RoadmapStatusRequest req;
    *req.mutable_robot() = file_.robot;
    *req.mutable_cell() = Moved(file_.cell, 0.01 * i);
    svc.RoadmapStatus(req);
  }
  EXPECT_EQ(svc.cell_cache().cells, 1u);
  EXPECT_EQ(svc.cell_cache().evictions, 2u);
}

TEST(CacheDir, OldestRoadmapFilesGoFirstAndOthersAreKept) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("cache_dir_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto now = fs::file_time_type::clock::now();
  for (int i = 0; i < 5; ++i) {  // roadmap-0 oldest
    const fs::path f = dir / ("roadmap-" + std::to_string(i) + "-empty.bin");
    std::ofstream(f) << std::string(100, 'x');
    fs::last_write_time(f, now - std::chrono::hours(10 - i));
  }
  std::ofstream(dir / "notes.txt") << std::string(1000, 'y');
  const std::string keep = (dir / "roadmap-0-empty.bin").string();  // just written, though oldest
  EXPECT_EQ(BoundCacheDir(dir.string(), keep, CacheDirLimits{.max_bytes = 1 << 20, .max_files = 3}), 2);
  EXPECT_TRUE(fs::exists(dir / "roadmap-0-empty.bin"));
  EXPECT_FALSE(fs::exists(dir / "roadmap-1-empty.bin"));
  EXPECT_FALSE(fs::exists(dir / "roadmap-2-empty.bin"));
  EXPECT_TRUE(fs::exists(dir / "roadmap-3-empty.bin"));
  EXPECT_TRUE(fs::exists(dir / "roadmap-4-empty.bin"));
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
  // By bytes: 250 bytes leave room for two of the three.
  EXPECT_EQ(BoundCacheDir(dir.string(), "", CacheDirLimits{.max_bytes = 250, .max_files = 10}), 1);
  EXPECT_FALSE(fs::exists(dir / "roadmap-0-empty.bin"));
  EXPECT_TRUE(fs::exists(dir / "roadmap-4-empty.bin"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cellplan::path

namespace cellplan::path {
namespace {

// Issue #15: the world of one query.
class QueryWorldDemo : public DemoCell {
 protected:
  v1::PresentWorkpiece Present(const std::string& id, const Eigen::Isometry3d& pose) {
    v1::PresentWorkpiece w;
    w.set_id(id);
    w.set_type("box");
    kinematics::PoseToProto(pose, w.mutable_pose());
    return w;
  }
  // Every 0.2 deg of the waypoints in `world`.
  void ExpectValidIn(const QueryWorld& world, const v1::Segment& s) {
    std::vector<Joints> wp;
    for (const auto& w : s.waypoints()) wp.push_back(kinematics::JointsFromProto(w, "w"));
    for (size_t i = 0; i + 1 < wp.size(); ++i) {
      const int n = std::max(1, int(std::ceil((wp[i + 1] - wp[i]).cwiseAbs().maxCoeff() /
                                              (0.2 * M_PI / 180))));
      for (int k = 0; k <= n; ++k) {
        const StateCheck r = world.Check(wp[i] + (wp[i + 1] - wp[i]) * (double(k) / n));
        ASSERT_TRUE(r.valid) << r.body_a << " / " << r.body_b << " segment " << i;
      }
    }
  }
};

TEST_F(QueryWorldDemo, APresentPieceInTheStraightMoveIsGoneAround) {
  PathService svc(options_);
  ASSERT_TRUE(svc.WaitUntilBuilt(file_.robot, file_.cell, "empty", std::chrono::seconds(60)));
  v1::PlanSegmentRequest req = Request(testing::Home(), grasp_, "");
  const v1::PlanSegmentResponse free = svc.PlanSegment(req);
  ASSERT_EQ(free.outcome(), v1::SEGMENT_PLANNED);
  ASSERT_EQ(free.segment().planner(), "direct");
  // A piece where the forearm passes halfway along the straight move.
  const Joints mid = (testing::Home() + grasp_) / 2;
  Eigen::Isometry3d at = Eigen::Isometry3d::Identity();
  at.translation() = kinematics::LinkFrames(robot_, mid)[4].translation();
  *req.mutable_segment()->add_present() = Present("in_the_way", at);
  const v1::PlanSegmentResponse around = svc.PlanSegment(req);
  ASSERT_EQ(around.outcome(), v1::SEGMENT_PLANNED) << around.detail();
  EXPECT_NE(around.segment().planner(), "direct");
  EXPECT_NE(around.segment().stats().tried().find("workpiece:in_the_way"), std::string::npos)
      << around.segment().stats().tried();
  const QueryWorld world(*model_, req.segment(), testing::Home(), grasp_, "segment");
  ExpectValidIn(world, around.segment());
  // The shared roadmap is not changed by one query's pieces: the same move without it is direct.
  req.mutable_segment()->clear_present();
  EXPECT_EQ(svc.PlanSegment(req).segment().planner(), "direct");
}

TEST_F(QueryWorldDemo, BadPresentPiecesNameTheirField) {
  PathService svc(options_);
  v1::PlanSegmentRequest req = Request(testing::Home(), grasp_, "");
  *req.mutable_segment()->add_present() = Present("a", Eigen::Isometry3d::Identity());
  *req.mutable_segment()->add_present() = Present("b", Eigen::Isometry3d::Identity());
  req.mutable_segment()->mutable_present(1)->set_type("sphere");
  try {
    svc.PlanSegment(req);
    ADD_FAILURE() << "accepted an unknown type";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "segment.present[1].type");
  }
  req.mutable_segment()->mutable_present(1)->set_type("box");
  req.mutable_segment()->mutable_present(1)->mutable_pose()->set_m(5, 3.0);
  try {
    svc.PlanSegment(req);
    ADD_FAILURE() << "accepted a pose that is not rigid";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "segment.present[1].pose");
  }
}

TEST_F(QueryWorldDemo, TheHeldPieceTouchesItsSupportOnlyInTheContactZone) {
  // A transfer from the grasp to the put-down, the linear moves off: its ends are rest poses (the
  // piece touches the tray, the fixture), so contact within the contact zone of its two ends only.
  v1::SegmentSpec spec;
  spec.set_holding("box");
  const QueryWorld world(*model_, spec, grasp_, put_, "segment");
  EXPECT_TRUE(world.Check(grasp_).valid);
  EXPECT_TRUE(world.Check(put_).valid);
  // The piece on the fixture at another slot, 12 cm away: no contact allowed there (the zone of
  // a transfer's rest end is kTransferRestZone, 3 cm, query_world.h).
  const auto other_slot =
      testing::TopDownConfig(robot_, *model_, 0.33, 0.325, 0.06, 0.0, "box", put_);
  ASSERT_TRUE(other_slot.has_value());
  const StateCheck dragged = world.Check(*other_slot);
  EXPECT_FALSE(dragged.valid);
  EXPECT_EQ(dragged.body_b, "fixture");
  // 3 mm above the put-down: within the zone.
  const auto above = testing::TopDownConfig(robot_, *model_, 0.45, 0.325, 0.063, 0.0, "box", put_);
  ASSERT_TRUE(above.has_value());
  EXPECT_TRUE(world.Check(*above).valid);
  // A transfer between clear ends (the linear moves on: retreat end to approach start) allows no
  // contact at all, not even at the put-down or the grasp.
  const auto high = testing::TopDownConfig(robot_, *model_, 0.45, 0.325, 0.11, 0.0, "box", put_);
  const auto lifted_grasp = testing::TopDownConfig(robot_, *model_, 0.40, -0.30, 0.09, 0.0, "box", grasp_);
  ASSERT_TRUE(high.has_value());
  ASSERT_TRUE(lifted_grasp.has_value());
  const QueryWorld carry(*model_, spec, *lifted_grasp, *high, "segment");
  EXPECT_TRUE(carry.Check(*high).valid);
  EXPECT_FALSE(carry.Check(put_).valid);
  EXPECT_FALSE(carry.Check(*above).valid);
  EXPECT_FALSE(carry.Check(grasp_).valid);
  // A grasp retreat has the tray pair at its start only; a put approach the fixture pair within
  // the 5 mm contact zone of its goal only.
  spec.set_kind(v1::SEGMENT_KIND_GRASP_RETREAT);
  const QueryWorld retreat(*model_, spec, grasp_, put_, "segment");
  EXPECT_TRUE(retreat.Check(grasp_).valid);
  EXPECT_FALSE(retreat.Check(put_).valid);
  spec.set_kind(v1::SEGMENT_KIND_PUT_APPROACH);
  const QueryWorld approach(*model_, spec, *other_slot, put_, "segment");
  EXPECT_TRUE(approach.Check(put_).valid);
  EXPECT_FALSE(approach.Check(*other_slot).valid);
  const auto near_slot =
      testing::TopDownConfig(robot_, *model_, 0.45 + 0.008, 0.325, 0.06, 0.0, "box", put_);
  ASSERT_TRUE(near_slot.has_value());
  EXPECT_FALSE(approach.Check(*near_slot).valid);  // 8 mm along the fixture: outside the zone
}

TEST_F(QueryWorldDemo, ACarryMoveDraggingThePieceThroughTheFixtureIsRejected) {
  PathService svc(options_);
  const auto other_slot =
      testing::TopDownConfig(robot_, *model_, 0.33, 0.325, 0.06, 0.0, "box", put_);
  ASSERT_TRUE(other_slot.has_value());
  // Landing in slot B from slot A along the fixture: slot A is outside the zone of this put
  // approach's rest pose, so the piece may not touch the fixture there.
  v1::PlanSegmentRequest req = Request(*other_slot, put_, "box");
  req.mutable_segment()->set_kind(v1::SEGMENT_KIND_PUT_APPROACH);
  const v1::PlanSegmentResponse r = svc.PlanSegment(req);
  EXPECT_EQ(r.outcome(), v1::SEGMENT_START_OR_GOAL_INVALID);
  EXPECT_EQ(r.field(), "segment.start");
  EXPECT_NE(r.detail().find("held:box touches fixture"), std::string::npos) << r.detail();
  // Straight down from 4 cm above slot B it plans, and no configuration of the path but the last
  // 5 mm touches.
  const auto lifted = testing::TopDownConfig(robot_, *model_, 0.45, 0.325, 0.10, 0.0, "box", put_);
  ASSERT_TRUE(lifted.has_value());
  req = Request(*lifted, put_, "box");
  req.mutable_segment()->set_kind(v1::SEGMENT_KIND_PUT_APPROACH);
  const v1::PlanSegmentResponse ok = svc.PlanSegment(req);
  ASSERT_EQ(ok.outcome(), v1::SEGMENT_PLANNED) << ok.detail();
  const QueryWorld world(*model_, req.segment(), *lifted, put_, "segment");
  ExpectValidIn(world, ok.segment());
}

}  // namespace
}  // namespace cellplan::path
