// Contract test: cellplan-path's budget rule, caps and memory budget over a real socket. Each
// case asserts the exact status code and that the service is healthy and plans a good segment
// right after.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "cellplan/v1/health.pb.h"
#include "cellplan/v1/path.pb.h"
#include "common/rpc/client.h"
#include "tests/support/service_process.h"
#include "tests/unit/path/demo_util.h"

namespace cellplan::path {
namespace {

namespace fs = std::filesystem;
using cellplan::testing::ServiceProcess;
using std::chrono::milliseconds;

const std::string kExe = std::string(CELLPLAN_BIN_DIR) + "/cellplan-path";
constexpr char kPlan[] = "cellplan.v1.PathService/PlanSegment";

class PathLimits : public ::testing::Test {
 protected:
  void Start(std::vector<std::string> extra = {}, const std::string& roadmap_nodes = "100") {
    cache_ = fs::path(::testing::TempDir()) / ("path_limits_" + std::to_string(::getpid()));
    fs::remove_all(cache_);
    std::vector<std::string> args{"--cache-dir", cache_.string(), "--roadmap-nodes", roadmap_nodes, "--workers", "1"};
    args.insert(args.end(), extra.begin(), extra.end());
    proc_ = std::make_unique<ServiceProcess>(ServiceProcess::OnFreePort(kExe, args));
    ASSERT_TRUE(proc_->started());
    const Status up = proc_->WaitHealthy("cellplan.v1.PathService");
    ASSERT_TRUE(up.ok()) << up.ToString() << "\n" << proc_->Log();
    client_ = proc_->MakeClient();
    file_ = testing::LoadDemoCell();
  }
  void TearDown() override {
    client_.reset();
    proc_.reset();
    fs::remove_all(cache_);
  }

  // Home to a slightly turned base: a free straight move.
  v1::PlanSegmentRequest Good() {
    v1::PlanSegmentRequest req;
    *req.mutable_robot() = file_.robot;
    *req.mutable_cell() = file_.cell;
    kinematics::Joints goal = testing::Home();
    goal[0] += 0.2;
    kinematics::JointsToProto(testing::Home(), req.mutable_segment()->mutable_start());
    kinematics::JointsToProto(goal, req.mutable_segment()->mutable_goal());
    return req;
  }

  void ExpectHealthyAndServing() {
    v1::HealthResponse h;
    ASSERT_TRUE(proc_->Health("cellplan.v1.PathService", &h).ok()) << proc_->Log();
    EXPECT_EQ(h.status(), v1::HealthResponse::SERVING);
    v1::PlanSegmentResponse resp;
    const Status s = client_->Call(kPlan, Good(), &resp, {milliseconds(5000), true});
    ASSERT_TRUE(s.ok()) << s.ToString() << "\n" << proc_->Log();
    EXPECT_GE(resp.segment().points_size(), 2);
  }

  std::unique_ptr<ServiceProcess> proc_;
  std::unique_ptr<rpc::Client> client_;
  fs::path cache_;
  config::CellFile file_;
};

TEST_F(PathLimits, BadSegmentBudgetsAreInvalidArgumentNamingTheMaximum) {
  ASSERT_NO_FATAL_FAILURE(Start());
  for (double b : {std::nan(""), std::numeric_limits<double>::infinity(), -5.0, 1e300}) {
    SCOPED_TRACE(b);
    v1::PlanSegmentRequest req = Good();
    req.mutable_options()->set_time_budget_ms(b);
    v1::PlanSegmentResponse resp;
    Status s = client_->Call(kPlan, req, &resp, {milliseconds(5000), true});
    EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << s.ToString();
    EXPECT_EQ(s.field, "options.time_budget_ms");
    EXPECT_NE(s.message.find("600000"), std::string::npos) << s.message;
    // The streaming method refuses the whole call, not each segment.
    v1::PlanSegmentsRequest many;
    *many.mutable_robot() = req.robot();
    *many.mutable_cell() = req.cell();
    *many.add_segments() = req.segment();
    *many.mutable_options() = req.options();
    std::vector<v1::PlanSegmentsItem> items;
    s = client_->CallStream<v1::PlanSegmentsItem>(
        "cellplan.v1.PathService/PlanSegments", many,
        [&](const v1::PlanSegmentsItem& item) { items.push_back(item); }, {milliseconds(5000), true});
    EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << s.ToString();
    EXPECT_EQ(s.field, "options.time_budget_ms");
    EXPECT_TRUE(items.empty());
  }
  ExpectHealthyAndServing();
}

TEST_F(PathLimits, SegmentAndConfigCapsAreResourceExhausted) {
  ASSERT_NO_FATAL_FAILURE(Start());
  v1::PlanSegmentsRequest many;
  *many.mutable_robot() = file_.robot;
  *many.mutable_cell() = file_.cell;
  for (int i = 0; i < 1001; ++i) *many.add_segments() = Good().segment();
  Status s = client_->CallStream<v1::PlanSegmentsItem>(
      "cellplan.v1.PathService/PlanSegments", many, [](const v1::PlanSegmentsItem&) {},
      {milliseconds(5000), true});
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_EQ(s.field, "segments");
  EXPECT_NE(s.message.find("at most 1000"), std::string::npos) << s.message;
  v1::LocateConfigsRequest loc;
  *loc.mutable_robot() = file_.robot;
  *loc.mutable_cell() = file_.cell;
  for (int i = 0; i < 10001; ++i) kinematics::JointsToProto(testing::Home(), loc.add_configs());
  v1::LocateConfigsResponse lr;
  s = client_->Call("cellplan.v1.PathService/LocateConfigs", loc, &lr, {milliseconds(5000), true});
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_EQ(s.field, "configs");
  ExpectHealthyAndServing();
}

TEST_F(PathLimits, MemoryBudgetRefusesACellThatDoesNotFit) {
  ASSERT_NO_FATAL_FAILURE(Start({"--max-memory-mb", "6"}));
  // The demo cell fits; one with 1 MB of obstacle names (the request is admitted at 4 MB, the
  // parsed cell is estimated at 8 MB) does not.
  v1::PlanSegmentRequest big = Good();
  for (int i = 0; i < 1000; ++i) {
    v1::Obstacle* o = big.mutable_cell()->add_obstacles();
    o->set_name(std::string(1000, 'a' + i % 26) + std::to_string(i));
    o->mutable_shape()->mutable_box()->set_x(0.01);
    o->mutable_shape()->mutable_box()->set_y(0.01);
    o->mutable_shape()->mutable_box()->set_z(0.01);
  }
  v1::PlanSegmentResponse resp;
  const Status s = client_->Call(kPlan, big, &resp, {milliseconds(5000), true});
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_NE(s.message.find("CELLPLAN_PATH_MAX_MEMORY_MB"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("a new cell"), std::string::npos) << s.message;
  ExpectHealthyAndServing();
}

TEST_F(PathLimits, RoadmapOverTheBudgetIsNotBuiltAndSegmentsStillPlan) {
  // 20000 roadmap nodes are estimated at about 8 MiB per context, over a 6 MiB budget. The budget
  // leaves room for the demo cell's real UR5 (its meshes, spheres and convex parts: ~3.5 MiB) and a
  // RoadmapStatus request carrying it (0.28 MB of STL bytes: 1.1 MiB), not for the roadmap.
  ASSERT_NO_FATAL_FAILURE(Start({"--max-memory-mb", "6"}, "20000"));
  v1::PlanSegmentResponse resp;
  const Status s = client_->Call(kPlan, Good(), &resp, {milliseconds(5000), true});
  ASSERT_TRUE(s.ok()) << s.ToString() << "\n" << proc_->Log();
  EXPECT_EQ(resp.segment().planner(), "direct");
  v1::RoadmapStatusRequest st;
  *st.mutable_robot() = file_.robot;
  *st.mutable_cell() = file_.cell;
  v1::RoadmapStatusResponse sr;
  const Status rs = client_->Call("cellplan.v1.PathService/RoadmapStatus", st, &sr, {milliseconds(5000), true});
  ASSERT_TRUE(rs.ok()) << rs.ToString() << "\n" << proc_->Log();
  for (const auto& r : sr.roadmaps()) {
    EXPECT_FALSE(r.built()) << r.context();
    EXPECT_EQ(r.nodes(), 0u) << r.context();
  }
  EXPECT_NE(proc_->Log().find("memory budget"), std::string::npos) << proc_->Log();
  ExpectHealthyAndServing();
}

}  // namespace
}  // namespace cellplan::path
