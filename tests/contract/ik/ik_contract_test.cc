// Contract test: the real cellplan-ik process on a free port: Health, a demo-cell batch with an
// unreachable workpiece, and a malformed pose (INVALID_ARGUMENT naming the field).
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "cellplan/v1/health.pb.h"
#include "cellplan/v1/ik.pb.h"
#include "common/config/cell_file.h"
#include "common/rpc/client.h"
#include "tests/support/mesh_path_request.h"
#include "tests/support/service_process.h"
#include "tests/unit/ik/demo_workpieces.h"

namespace cellplan {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

const std::string kBin = std::string(CELLPLAN_BIN_DIR) + "/cellplan-ik";
constexpr char kSolve[] = "cellplan.v1.IkService/SolveWorkpieces";

v1::SolveWorkpiecesRequest DemoBatch(int n) {
  static const config::CellFile cell =
      config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml");
  v1::SolveWorkpiecesRequest req;
  *req.mutable_robot() = cell.robot;
  *req.mutable_cell() = cell.cell;
  for (int i = 0; i < n; ++i) *req.add_workpieces() = ik::testing::DemoWorkpiece(i);
  return req;
}

class IkProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    proc_ = std::make_unique<testing::ServiceProcess>(
        testing::ServiceProcess::OnFreePort(kBin, {"--workers", "2"}));
    ASSERT_TRUE(proc_->started());
    client_ = proc_->MakeClient();
  }

  void TearDown() override {
    client_.reset();
    proc_.reset();
  }

  Status WaitHealthy(v1::HealthResponse* h) { return proc_->Health("cellplan.v1.IkService", h); }

  std::string Log() const { return proc_->Log(); }

  std::unique_ptr<testing::ServiceProcess> proc_;
  std::unique_ptr<rpc::Client> client_;
};

TEST_F(IkProcess, HealthAndDemoBatchWithUnreachableWorkpiece) {
  v1::HealthResponse health;
  ASSERT_TRUE(WaitHealthy(&health).ok()) << Log();
  EXPECT_EQ(health.status(), v1::HealthResponse::SERVING);
  EXPECT_EQ(health.service(), "cellplan.v1.IkService");

  v1::SolveWorkpiecesRequest req = DemoBatch(6);
  *req.add_workpieces() = ik::testing::MakeWorkpiece(
      "unreachable", ik::testing::ToolDownPose(1.8, -0.3, 0.04, 0),
      ik::testing::ToolDownPose(0.30, 0.175, 0.06, 0));
  v1::SolveWorkpiecesResponse resp;
  const Status s = client_->Call(kSolve, req, &resp, {milliseconds(10000), true});
  ASSERT_TRUE(s.ok()) << s.ToString() << "\n" << Log();
  ASSERT_EQ(resp.workpieces_size(), 7);
  EXPECT_FALSE(resp.cell_hash().empty());
  for (int i = 0; i < 6; ++i) {
    const auto& w = resp.workpieces(i);
    EXPECT_EQ(w.id(), "wp" + std::to_string(i));
    EXPECT_TRUE(w.feasible()) << w.reason();
    EXPECT_GT(w.grasp_size(), 0);
    EXPECT_GT(w.putaway_size(), 0);
    for (const auto& c : w.grasp()) EXPECT_EQ(c.config().q_size(), 6);
  }
  const auto& bad = resp.workpieces(6);
  EXPECT_EQ(bad.id(), "unreachable");
  EXPECT_FALSE(bad.feasible());
  EXPECT_EQ(bad.grasp_size(), 0);
  EXPECT_NE(bad.reason().find("out of reach"), std::string::npos) << bad.reason();
  ASSERT_GT(bad.grasp_rejected_size(), 0);
  EXPECT_EQ(bad.grasp_rejected(0).reason(), v1::OUT_OF_REACH);
}

TEST_F(IkProcess, MalformedPoseIsInvalidArgumentNamingTheField) {
  v1::HealthResponse health;
  ASSERT_TRUE(WaitHealthy(&health).ok()) << Log();
  v1::SolveWorkpiecesRequest req = DemoBatch(5);
  req.mutable_workpieces(3)->mutable_grasp_poses(0)->set_m(12, 0.5);  // last row not 0 0 0 1
  v1::SolveWorkpiecesResponse resp;
  Status s = client_->Call(kSolve, req, &resp, {milliseconds(10000), false});
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_EQ(s.field, "workpieces[3].grasp_poses[0]") << s.ToString();
  EXPECT_EQ(resp.workpieces_size(), 0);

  req = DemoBatch(2);
  req.mutable_robot()->add_v_max(-1);
  s = client_->Call(kSolve, req, &resp, {milliseconds(10000), false});
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_EQ(s.field, "robot.v_max") << s.ToString();

  // The service is still serving after bad input.
  req = DemoBatch(1);
  s = client_->Call(kSolve, req, &resp, {milliseconds(10000), true});
  EXPECT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(resp.workpieces_size(), 1);
}

// Issue 13: a mesh path on the wire is refused at once (no file is opened: /dev/zero would never end),
// naming the field, for obstacles and for the robot's link geometry; a good request still works.
TEST_F(IkProcess, MeshPathsAreRefusedWithoutTouchingTheFileSystem) {
  v1::HealthResponse health;
  ASSERT_TRUE(WaitHealthy(&health).ok()) << Log();
  for (const char* path : {"/etc/shadow", "/dev/zero"}) {
    for (const bool on_robot : {false, true}) {
      v1::SolveWorkpiecesRequest req = DemoBatch(1);
      const std::string field =
          cellplan::testing::PutMeshPath(path, on_robot, req.mutable_robot(), req.mutable_cell());
      v1::SolveWorkpiecesResponse resp;
      const auto t0 = Clock::now();
      const Status s = client_->Call(kSolve, req, &resp, {milliseconds(10000), false});
      EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << path << ": " << s.ToString();
      EXPECT_EQ(s.field, field) << s.ToString();
      EXPECT_LT(Clock::now() - t0, std::chrono::seconds(2)) << path;
    }
  }
  v1::SolveWorkpiecesResponse resp;
  const Status s = client_->Call(kSolve, DemoBatch(1), &resp, {milliseconds(10000), true});
  EXPECT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(resp.workpieces_size(), 1);
}

TEST_F(IkProcess, SceneNamedByHashIsATypedAnswerUntilSentOnce) {
  v1::HealthResponse health;
  ASSERT_TRUE(WaitHealthy(&health).ok()) << Log();
  const v1::SolveWorkpiecesRequest full = DemoBatch(2);
  v1::SolveWorkpiecesRequest by_hash = full;
  by_hash.clear_robot();
  by_hash.clear_cell();
  by_hash.set_scene_hash(config::CellContentHash(full.robot(), full.cell()));
  v1::SolveWorkpiecesResponse resp;
  Status s = client_->Call(kSolve, by_hash, &resp, {milliseconds(10000), true});
  ASSERT_TRUE(s.ok()) << s.ToString();  // OK with a typed answer, not NOT_FOUND
  EXPECT_EQ(resp.scene(), v1::SCENE_UNKNOWN);
  EXPECT_EQ(resp.workpieces_size(), 0);
  s = client_->Call(kSolve, full, &resp, {milliseconds(10000), true});
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(resp.scene(), v1::SCENE_OK);
  EXPECT_EQ(resp.cell_hash(), by_hash.scene_hash());
  s = client_->Call(kSolve, by_hash, &resp, {milliseconds(10000), true});
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(resp.scene(), v1::SCENE_OK);
  EXPECT_EQ(resp.workpieces_size(), 2);
  by_hash.set_scene_hash("not-a-hash");
  s = client_->Call(kSolve, by_hash, &resp, {milliseconds(10000), true});
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_EQ(s.field, "scene_hash");
  ASSERT_TRUE(client_->Call(kSolve, full, &resp, {milliseconds(10000), true}).ok());
}

}  // namespace
}  // namespace cellplan

namespace cellplan {
namespace {

// Issue 15: with the tray sent, a grasp whose open fingers touch a neighbour is kept with
// blocked_by naming it. A (yaw -0.6) has B 6 cm away along its grip axis (tool y); B is turned
// 90 deg more, so its fingers close across that line and clear A; C is far from both.
TEST_F(IkProcess, GraspsBlockedByATrayNeighbourNameIt) {
  v1::HealthResponse health;
  ASSERT_TRUE(WaitHealthy(&health).ok()) << Log();
  v1::SolveWorkpiecesRequest req = DemoBatch(0);
  const auto put = [](int k) { return ik::testing::ToolDownPose(0.30 + 0.05 * k, 0.175, 0.06, 0); };
  constexpr double kYaw = -0.6;
  const Eigen::Vector3d grip = Eigen::Vector3d(std::sin(kYaw), -std::cos(kYaw), 0);  // A's tool y
  const Eigen::Vector3d pa(0.40, -0.30, 0.04), pb = pa - 0.06 * grip;
  const Eigen::Isometry3d a = ik::testing::ToolDownPose(pa.x(), pa.y(), 0.04, kYaw);
  const Eigen::Isometry3d b = ik::testing::ToolDownPose(pb.x(), pb.y(), 0.04, kYaw + M_PI / 2);
  const Eigen::Isometry3d c = ik::testing::ToolDownPose(0.28, -0.40, 0.04, kYaw);
  ASSERT_NEAR((a.linear().col(1) - grip).norm(), 0, 1e-12);
  *req.add_workpieces() = ik::testing::MakeWorkpiece("A", a, put(0));
  *req.add_workpieces() = ik::testing::MakeWorkpiece("B", b, put(1));
  *req.add_workpieces() = ik::testing::MakeWorkpiece("C", c, put(2));
  // No linear moves here: this checks the open fingers at the grasp (the linear moves use the
  // same check along their dense configurations).
  v1::SolveWorkpiecesResponse without;
  Status s = client_->Call(kSolve, req, &without, {milliseconds(20000), true});
  ASSERT_TRUE(s.ok()) << s.ToString() << "\n" << Log();
  for (const auto& w : without.workpieces()) {
    ASSERT_TRUE(w.feasible()) << w.id() << ": " << w.reason();
    for (const auto& g : w.grasp()) EXPECT_EQ(g.blocked_by_size(), 0) << w.id();
  }
  for (const auto& [id, pose] : {std::pair{"A", a}, std::pair{"B", b}, std::pair{"C", c}}) {
    auto* p = req.add_tray();
    p->set_id(id);
    p->set_type("box");
    kinematics::PoseToProto(pose, p->mutable_pose());
  }
  v1::SolveWorkpiecesResponse with;
  s = client_->Call(kSolve, req, &with, {milliseconds(20000), true});
  ASSERT_TRUE(s.ok()) << s.ToString() << "\n" << Log();
  ASSERT_EQ(with.workpieces_size(), 3);
  // The same candidates: a blocked grasp is kept, not dropped.
  for (int i = 0; i < 3; ++i) EXPECT_EQ(with.workpieces(i).grasp_size(), without.workpieces(i).grasp_size());
  ASSERT_GT(with.workpieces(0).grasp_size(), 0);
  for (const auto& g : with.workpieces(0).grasp()) {
    ASSERT_EQ(g.blocked_by_size(), 1);
    EXPECT_EQ(g.blocked_by(0), "B");
  }
  for (int i = 1; i < 3; ++i)
    for (const auto& g : with.workpieces(i).grasp()) EXPECT_EQ(g.blocked_by_size(), 0) << with.workpieces(i).id();
  // Put-downs are not checked against the tray.
  for (const auto& p : with.workpieces(0).putaway()) EXPECT_EQ(p.blocked_by_size(), 0);

  // A bad tray entry is INVALID_ARGUMENT naming it.
  req.mutable_tray(1)->set_type("sphere");
  s = client_->Call(kSolve, req, &with, {milliseconds(20000), false});
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_EQ(s.field, "tray[1].type") << s.ToString();
}

}  // namespace
}  // namespace cellplan
