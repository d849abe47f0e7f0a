// Starts the real cellplan-path on a free port with a temporary cache folder and talks to it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <filesystem>
#include <map>
#include <set>
#include <memory>
#include <thread>

#include "cellplan/v1/health.pb.h"
#include "cellplan/v1/path.pb.h"
#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/rpc/client.h"
#include "tests/support/mesh_path_request.h"
#include "tests/support/service_process.h"
#include "services/path/lib/query_world.h"
#include "tests/unit/path/demo_util.h"

namespace cellplan::path {
namespace {

namespace fs = std::filesystem;
using cellplan::testing::ServiceProcess;
using kinematics::Joints;

const std::string kExe = std::string(CELLPLAN_BIN_DIR) + "/cellplan-path";

class PathContract : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cache_ = fs::path(::testing::TempDir()) / ("path_contract_" + std::to_string(::getpid()));
    fs::remove_all(cache_);
    proc_ = std::make_unique<ServiceProcess>(ServiceProcess::OnFreePort(
        kExe, {"--cache-dir", cache_.string(), "--roadmap-nodes", "150", "--workers", "2"}));
    ASSERT_TRUE(proc_->started());
    const Status up = proc_->WaitHealthy("cellplan.v1.PathService");
    ASSERT_TRUE(up.ok()) << up.ToString() << "\n" << proc_->Log();
    rpc::ClientOptions o;
    o.endpoints = {proc_->endpoint()};
    client_ = new rpc::Client(o);
  }
  static void TearDownTestSuite() {
    delete client_;
    client_ = nullptr;
    proc_.reset();  // kills it
    fs::remove_all(cache_);
  }

  void SetUp() override {
    file_ = testing::LoadDemoCell();
    robot_ = kinematics::RobotFromProto(file_.robot);
    model_ = collision::CollisionModelFromProto(file_.robot, file_.cell);
    grasp_ = *testing::TopDownConfig(robot_, *model_, 0.35, -0.25, 0.04, 0.5, "", testing::Home());
    put_ = *testing::TopDownConfig(robot_, *model_, 0.40, 0.375, 0.06, 0.0, "box", grasp_);
  }

  void Fill(v1::SegmentSpec* s, uint32_t index, const Joints& a, const Joints& b,
            const std::string& holding) {
    s->set_index(index);
    kinematics::JointsToProto(a, s->mutable_start());
    kinematics::JointsToProto(b, s->mutable_goal());
    s->set_holding(holding);
  }

  rpc::CallOptions Opts() {
    rpc::CallOptions o;
    o.deadline = std::chrono::milliseconds(10000);
    return o;
  }

  static inline std::unique_ptr<ServiceProcess> proc_;
  static inline fs::path cache_;
  static inline rpc::Client* client_ = nullptr;
  config::CellFile file_;
  kinematics::RobotModel robot_;
  std::unique_ptr<collision::CollisionModel> model_;
  Joints grasp_, put_;
};

TEST_F(PathContract, PlanSegmentOnTheDemoCell) {
  v1::PlanSegmentRequest req;
  *req.mutable_robot() = file_.robot;
  *req.mutable_cell() = file_.cell;
  Fill(req.mutable_segment(), 3, grasp_, put_, "box");
  v1::PlanSegmentResponse resp;
  const Status s = client_->Call("cellplan.v1.PathService/PlanSegment", req, &resp, Opts());
  ASSERT_TRUE(s.ok()) << s.ToString();
  const v1::Segment& seg = resp.segment();
  EXPECT_EQ(seg.index(), 3u);
  EXPECT_TRUE(seg.planner() == "direct" || seg.planner() == "bump" || seg.planner() == "roadmap" ||
              seg.planner() == "rrtconnect");
  ASSERT_GE(seg.points_size(), 2);
  for (int j = 0; j < 6; ++j) {
    EXPECT_EQ(seg.points(0).q(j), grasp_[j]);
    EXPECT_EQ(seg.points(seg.points_size() - 1).q(j), put_[j]);
  }
  // Every timed point is collision-free with the held box, in the segment's world (issue #15:
  // the piece touches the tray and the fixture only near the grasp and the put-down).
  const QueryWorld world(*model_, req.segment(), grasp_, put_, "segment");
  for (const auto& p : seg.points()) {
    Joints q;
    for (int j = 0; j < 6; ++j) q[j] = p.q(j);
    const StateCheck r = world.Check(q);
    EXPECT_TRUE(r.valid) << "t=" << p.t() << " of " << seg.duration_s() << " " << r.body_a
                                 << "/" << r.body_b << " planner " << seg.planner() << " tried "
                                 << seg.stats().tried();
  }
  EXPECT_GT(seg.duration_s(), 0);
  EXPECT_GT(seg.straight_duration_s(), 0);
}

TEST_F(PathContract, GoalInCollisionIsATypedOutcomeAndTheServiceStaysUp) {
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  tcp.translation() = Eigen::Vector3d(0.45, 0.02, 0.15);  // inside the post
  tcp.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const auto sols = kinematics::SolveIk(robot_, tcp).solutions;
  ASSERT_FALSE(sols.empty());
  v1::PlanSegmentRequest req;
  *req.mutable_robot() = file_.robot;
  *req.mutable_cell() = file_.cell;
  Fill(req.mutable_segment(), 0, testing::Home(), sols.front().q, "");
  v1::PlanSegmentResponse resp;
  Status s = client_->Call("cellplan.v1.PathService/PlanSegment", req, &resp, Opts());
  ASSERT_TRUE(s.ok()) << s.ToString();  // a planning outcome, not a status
  EXPECT_EQ(resp.outcome(), v1::SEGMENT_START_OR_GOAL_INVALID);
  EXPECT_EQ(resp.field(), "segment.goal");
  EXPECT_NE(resp.detail().find("goal"), std::string::npos);
  // Wrong joint count: INVALID_ARGUMENT with the field.
  req.mutable_segment()->mutable_start()->clear_q();
  s = client_->Call("cellplan.v1.PathService/PlanSegment", req, &resp, Opts());
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_EQ(s.field.rfind("segment.start", 0), 0u) << s.field;
  v1::HealthResponse h;
  EXPECT_TRUE(client_->Call("cellplan.v1.PathService/Health", v1::HealthRequest(), &h, Opts()).ok());
}

TEST_F(PathContract, BudgetSpentIsATypedOutcomeNotADeadlineAndTheServiceStaysUp) {
  // The carry move from the tray to the fixture: its straight swing hits the post.
  bool blocked = false;
  v1::SegmentSpec carry;
  carry.set_holding("box");
  const QueryWorld world(*model_, carry, grasp_, put_, "segment");
  for (int k = 0; k <= 200 && !blocked; ++k) {
    blocked = !world.Check(grasp_ + (put_ - grasp_) * (k / 200.0)).valid;
  }
  ASSERT_TRUE(blocked) << "the demo move grasp -> put is expected to be blocked by the post";
  v1::PlanSegmentRequest req;
  *req.mutable_robot() = file_.robot;
  *req.mutable_cell() = file_.cell;
  Fill(req.mutable_segment(), 0, grasp_, put_, "box");
  req.mutable_options()->set_time_budget_ms(0.01);  // spent before the roadmap or RRTConnect start
  v1::PlanSegmentResponse resp;
  Status s = client_->Call("cellplan.v1.PathService/PlanSegment", req, &resp, Opts());
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(resp.outcome(), v1::SEGMENT_NO_PATH_IN_BUDGET);
  EXPECT_NE(resp.detail().find("no path within 0.01 ms"), std::string::npos) << resp.detail();
  EXPECT_NE(resp.detail().find("direct:blocked"), std::string::npos) << resp.detail();
  EXPECT_FALSE(resp.has_segment());
  // More budget: planned.
  req.mutable_options()->set_time_budget_ms(5000);
  s = client_->Call("cellplan.v1.PathService/PlanSegment", req, &resp, Opts());
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(resp.outcome(), v1::SEGMENT_PLANNED) << resp.detail();
  EXPECT_GE(resp.segment().points_size(), 2);
  v1::HealthResponse h;
  EXPECT_TRUE(client_->Call("cellplan.v1.PathService/Health", v1::HealthRequest(), &h, Opts()).ok());
}

TEST_F(PathContract, SceneNamedByHashIsUnknownUntilSentOnce) {
  // A scene this server has not seen: the demo cell with a wider safety margin.
  v1::CellModel cell = file_.cell;
  cell.set_safety_margin(0.006);
  const std::string hash = config::CellContentHash(file_.robot, cell);
  v1::PlanSegmentRequest by_hash;
  by_hash.set_scene_hash(hash);
  Fill(by_hash.mutable_segment(), 0, testing::Home(), grasp_, "");
  v1::PlanSegmentResponse resp;
  Status s = client_->Call("cellplan.v1.PathService/PlanSegment", by_hash, &resp, Opts());
  ASSERT_TRUE(s.ok()) << s.ToString();  // not NOT_FOUND: a typed answer
  EXPECT_EQ(resp.scene(), v1::SCENE_UNKNOWN);
  EXPECT_FALSE(resp.has_segment());
  v1::PlanSegmentRequest full = by_hash;
  *full.mutable_robot() = file_.robot;
  *full.mutable_cell() = cell;
  s = client_->Call("cellplan.v1.PathService/PlanSegment", full, &resp, Opts());
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(resp.scene(), v1::SCENE_OK);
  EXPECT_EQ(resp.outcome(), v1::SEGMENT_PLANNED) << resp.detail();
  s = client_->Call("cellplan.v1.PathService/PlanSegment", by_hash, &resp, Opts());
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(resp.scene(), v1::SCENE_OK);
  EXPECT_EQ(resp.outcome(), v1::SEGMENT_PLANNED) << resp.detail();
  // A hash that does not match what is sent.
  full.set_scene_hash(config::CellContentHash(file_.robot, file_.cell));
  s = client_->Call("cellplan.v1.PathService/PlanSegment", full, &resp, Opts());
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_EQ(s.field, "scene_hash");
  v1::HealthResponse h;
  EXPECT_TRUE(client_->Call("cellplan.v1.PathService/Health", v1::HealthRequest(), &h, Opts()).ok());
}

TEST(PathContractScenes, ARestartedReplicaAsksForTheSceneAgain) {
  const config::CellFile file = testing::LoadDemoCell();
  const std::string hash = config::CellContentHash(file.robot, file.cell);
  v1::LocateConfigsRequest by_hash;
  by_hash.set_scene_hash(hash);
  kinematics::JointsToProto(testing::Home(), by_hash.add_configs());
  v1::LocateConfigsRequest full = by_hash;
  *full.mutable_robot() = file.robot;
  *full.mutable_cell() = file.cell;
  rpc::CallOptions opts;
  opts.deadline = std::chrono::milliseconds(10000);
  for (int run = 0; run < 2; ++run) {
    SCOPED_TRACE("run " + std::to_string(run));
    ServiceProcess proc = ServiceProcess::OnFreePort(kExe, {"--cache-dir", "", "--roadmap-nodes", "100"});
    ASSERT_TRUE(proc.started());
    ASSERT_TRUE(proc.WaitHealthy("cellplan.v1.PathService").ok()) << proc.Log();
    rpc::ClientOptions o;
    o.endpoints = {proc.endpoint()};
    rpc::Client client(o);
    v1::LocateConfigsResponse resp;
    ASSERT_TRUE(client.Call("cellplan.v1.PathService/LocateConfigs", by_hash, &resp, opts).ok());
    EXPECT_EQ(resp.scene(), v1::SCENE_UNKNOWN);
    EXPECT_EQ(resp.locations_size(), 0);
    ASSERT_TRUE(client.Call("cellplan.v1.PathService/LocateConfigs", full, &resp, opts).ok());
    EXPECT_EQ(resp.scene(), v1::SCENE_OK);
    EXPECT_EQ(resp.locations_size(), 1);
    ASSERT_TRUE(client.Call("cellplan.v1.PathService/LocateConfigs", by_hash, &resp, opts).ok());
    EXPECT_EQ(resp.scene(), v1::SCENE_OK);
    EXPECT_EQ(resp.locations_size(), 1);
  }  // the process is killed here; the next one starts knowing nothing
}

TEST(PathContractScenes, TheCellCacheIsBoundedAndTheNameIsNoPartOfTheScene) {
  const config::CellFile file = testing::LoadDemoCell();
  const fs::path cache =
      fs::path(::testing::TempDir()) / ("path_contract_lru_" + std::to_string(::getpid()));
  fs::remove_all(cache);
  ServiceProcess proc = ServiceProcess::OnFreePort(
      kExe, {"--cache-dir", cache.string(), "--roadmap-nodes", "100", "--cell-cache-size", "2"});
  ASSERT_TRUE(proc.started());
  ASSERT_TRUE(proc.WaitHealthy("cellplan.v1.PathService").ok()) << proc.Log();
  rpc::ClientOptions o;
  o.endpoints = {proc.endpoint()};
  rpc::Client client(o);
  rpc::CallOptions opts;
  opts.deadline = std::chrono::milliseconds(10000);
  // Six cells that differ only in their name are one scene.
  std::set<std::string> hashes;
  for (int i = 0; i < 6; ++i) {
    v1::RoadmapStatusRequest req;
    *req.mutable_robot() = file.robot;
    *req.mutable_cell() = file.cell;
    req.mutable_cell()->set_name("cell-" + std::to_string(i));
    v1::RoadmapStatusResponse resp;
    ASSERT_TRUE(client.Call("cellplan.v1.PathService/RoadmapStatus", req, &resp, opts).ok());
    hashes.insert(resp.cell_hash());
  }
  EXPECT_EQ(hashes.size(), 1u);
  // Three that differ in geometry: the first is evicted (capacity 2).
  std::vector<std::string> geometric;
  for (int i = 1; i <= 3; ++i) {
    v1::RoadmapStatusRequest req;
    *req.mutable_robot() = file.robot;
    *req.mutable_cell() = file.cell;
    req.mutable_cell()->set_safety_margin(0.005 + 0.001 * i);
    v1::RoadmapStatusResponse resp;
    ASSERT_TRUE(client.Call("cellplan.v1.PathService/RoadmapStatus", req, &resp, opts).ok());
    geometric.push_back(resp.cell_hash());
  }
  v1::RoadmapStatusRequest first;
  first.set_scene_hash(geometric[0]);
  v1::RoadmapStatusResponse resp;
  ASSERT_TRUE(client.Call("cellplan.v1.PathService/RoadmapStatus", first, &resp, opts).ok());
  EXPECT_EQ(resp.scene(), v1::SCENE_UNKNOWN);
  first.set_scene_hash(geometric[2]);
  ASSERT_TRUE(client.Call("cellplan.v1.PathService/RoadmapStatus", first, &resp, opts).ok());
  EXPECT_EQ(resp.scene(), v1::SCENE_OK);
  v1::HealthResponse h;
  EXPECT_TRUE(client.Call("cellplan.v1.PathService/Health", v1::HealthRequest(), &h, opts).ok());
  EXPECT_NE(proc.Log().find("evicted from the cache"), std::string::npos) << proc.Log();
  proc.Kill();
  fs::remove_all(cache);
}

TEST_F(PathContract, PlanSegmentsStreamsEverySegmentTagged) {
  v1::PlanSegmentsRequest req;
  *req.mutable_robot() = file_.robot;
  *req.mutable_cell() = file_.cell;
  Fill(req.add_segments(), 0, testing::Home(), grasp_, "");
  Fill(req.add_segments(), 1, grasp_, put_, "box");
  Fill(req.add_segments(), 2, put_, testing::Home(), "");
  std::map<uint32_t, v1::PlanSegmentsItem> items;
  const Status s = client_->CallStream<v1::PlanSegmentsItem>(
      "cellplan.v1.PathService/PlanSegments", req,
      [&](const v1::PlanSegmentsItem& it) { items[it.index()] = it; }, Opts());
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_EQ(items.size(), 3u);
  for (auto& [i, it] : items) {
    EXPECT_TRUE(it.ok()) << it.error_message();
    EXPECT_EQ(it.segment().index(), i);
    EXPECT_GE(it.segment().points_size(), 2);
  }
}

TEST_F(PathContract, RoadmapStatusReportsEveryContextAndTheCacheFile) {
  v1::RoadmapStatusRequest req;
  *req.mutable_robot() = file_.robot;
  *req.mutable_cell() = file_.cell;
  v1::RoadmapStatusResponse resp;
  bool built = false;
  for (int i = 0; i < 200 && !built; ++i) {
    ASSERT_TRUE(client_->Call("cellplan.v1.PathService/RoadmapStatus", req, &resp, Opts()).ok());
    built = resp.roadmaps_size() == 2 && resp.roadmaps(0).built() && resp.roadmaps(1).built();
    if (!built) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(built);
  EXPECT_FALSE(resp.cell_hash().empty());
  EXPECT_EQ(resp.roadmaps(0).context(), "empty");
  EXPECT_EQ(resp.roadmaps(1).context(), "holding:box");
  for (const auto& r : resp.roadmaps()) {
    EXPECT_GT(r.nodes(), 100u);
    EXPECT_GT(r.edges(), 0u);
    EXPECT_GE(r.components(), 1u);
    EXPECT_TRUE(fs::exists(r.cache_file())) << r.cache_file();
  }
}

// --warm-cell: the demo cell's roadmaps are built and saved at start-up, before any request (the
// process gets no RPC at all here, so only the flag can have started the builds).
TEST_F(PathContract, LocateConfigsOverTheWire) {
  v1::LocateConfigsRequest req;
  *req.mutable_robot() = file_.robot;
  *req.mutable_cell() = file_.cell;
  req.set_holding("box");
  kinematics::JointsToProto(grasp_, req.add_configs());
  kinematics::JointsToProto(put_, req.add_configs());
  v1::LocateConfigsResponse resp;
  bool complete = false;
  for (int i = 0; i < 300 && !complete; ++i) {
    const Status s = client_->Call("cellplan.v1.PathService/LocateConfigs", req, &resp, Opts());
    ASSERT_TRUE(s.ok()) << s.ToString();
    ASSERT_EQ(resp.locations_size(), 2);
    complete = resp.roadmap_complete();
    if (!complete) {
      EXPECT_EQ(resp.locations(0).status(), v1::LOCATION_UNKNOWN);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  ASSERT_TRUE(complete);
  for (const auto& l : resp.locations()) {
    EXPECT_EQ(l.status(), v1::LOCATION_LOCATED);
    EXPECT_GE(l.component(), 1u);
    EXPECT_LE(l.component(), resp.roadmap_components());
  }
  req.mutable_configs(1)->clear_q();
  const Status bad = client_->Call("cellplan.v1.PathService/LocateConfigs", req, &resp, Opts());
  EXPECT_EQ(bad.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.field.rfind("configs[1]", 0), 0u) << bad.ToString();
}

TEST_F(PathContract, EstimateMovesOverTheWire) {
  v1::EstimateMovesRequest req;
  *req.mutable_robot() = file_.robot;
  *req.mutable_cell() = file_.cell;
  req.set_holding("box");
  kinematics::JointsToProto(grasp_, req.add_configs());
  kinematics::JointsToProto(put_, req.add_configs());
  req.add_moves()->set_to(1);
  auto* back = req.add_moves();
  back->set_from(1);
  v1::EstimateMovesResponse resp;
  bool complete = false;
  for (int i = 0; i < 300 && !complete; ++i) {
    const Status s = client_->Call("cellplan.v1.PathService/EstimateMoves", req, &resp, Opts());
    ASSERT_TRUE(s.ok()) << s.ToString();
    ASSERT_EQ(resp.estimates_size(), 2);
    complete = resp.roadmap_complete();
    if (!complete) {
      EXPECT_EQ(resp.estimates(0).source(), v1::ESTIMATE_UNKNOWN);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  ASSERT_TRUE(complete);
  for (const auto& e : resp.estimates()) {
    EXPECT_NE(e.source(), v1::ESTIMATE_UNKNOWN);
    if (e.source() != v1::ESTIMATE_NO_PATH) {
      EXPECT_GT(e.time_s(), 0);
    }
  }
  req.mutable_moves(0)->set_to(5);
  const Status bad = client_->Call("cellplan.v1.PathService/EstimateMoves", req, &resp, Opts());
  EXPECT_EQ(bad.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.field, "moves[0]") << bad.ToString();
}

TEST(PathContractWarmCell, WarmCellBuildsAndPersistsEveryContextWithoutARequest) {
  const fs::path cache =
      fs::path(::testing::TempDir()) / ("path_contract_warm_" + std::to_string(::getpid()));
  fs::remove_all(cache);
  const std::string cell = std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml";
  ServiceProcess proc = ServiceProcess::OnFreePort(
      kExe, {"--cache-dir", cache.string(), "--roadmap-nodes", "120", "--warm-cell", cell});
  ASSERT_TRUE(proc.started());
  auto count_files = [&] {
    int n = 0;
    std::error_code ec;
    for (const auto& f : fs::directory_iterator(cache, ec)) {
      if (f.path().extension() == ".bin") ++n;
    }
    return n;
  };
  for (int i = 0; i < 300 && count_files() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(count_files(), 2) << "expected the empty and holding:box roadmaps in " << cache;
  ::kill(proc.pid(), SIGTERM);
  const std::optional<int> status = proc.WaitExit(std::chrono::seconds(10));
  ASSERT_TRUE(status.has_value()) << "cellplan-path did not exit within 10 s of SIGTERM";
  EXPECT_TRUE(WIFEXITED(*status)) << "cellplan-path did not exit cleanly on SIGTERM";
  fs::remove_all(cache);
}

// Issue 13: a mesh path on the wire is refused at once (no file is opened: /dev/zero would never end),
// naming the field, for obstacles and for the robot's link geometry; a good request still works.
TEST_F(PathContract, MeshPathsAreRefusedWithoutTouchingTheFileSystem) {
  for (const char* path : {"/etc/shadow", "/dev/zero"}) {
    for (const bool on_robot : {false, true}) {
      v1::PlanSegmentRequest req;
      *req.mutable_robot() = file_.robot;
      *req.mutable_cell() = file_.cell;
      const std::string field =
          cellplan::testing::PutMeshPath(path, on_robot, req.mutable_robot(), req.mutable_cell());
      Fill(req.mutable_segment(), 0, testing::Home(), grasp_, "");
      v1::PlanSegmentResponse resp;
      const auto t0 = std::chrono::steady_clock::now();
      const Status s = client_->Call("cellplan.v1.PathService/PlanSegment", req, &resp, Opts());
      EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << path << ": " << s.ToString();
      EXPECT_EQ(s.field, field) << s.ToString();
      EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2)) << path;
    }
  }
  v1::PlanSegmentRequest good;
  *good.mutable_robot() = file_.robot;
  *good.mutable_cell() = file_.cell;
  Fill(good.mutable_segment(), 1, testing::Home(), grasp_, "");
  v1::PlanSegmentResponse resp;
  const Status s = client_->Call("cellplan.v1.PathService/PlanSegment", good, &resp, Opts());
  EXPECT_TRUE(s.ok()) << s.ToString();
}

}  // namespace
}  // namespace cellplan::path
