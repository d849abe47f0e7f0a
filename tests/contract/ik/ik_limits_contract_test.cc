// Contract test: cellplan-ik's caps, deadline and memory budget over a real socket. Each case
// asserts the exact status code, that the answer is prompt, and that the service is healthy and
// answers a good request right after (one worker: a service still busy with the refused work
// could not).
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "cellplan/v1/health.pb.h"
#include "cellplan/v1/ik.pb.h"
#include "common/config/cell_file.h"
#include "common/rpc/client.h"
#include "tests/support/service_process.h"
#include "tests/unit/ik/demo_workpieces.h"

namespace cellplan {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

const std::string kBin = std::string(CELLPLAN_BIN_DIR) + "/cellplan-ik";
constexpr char kSolve[] = "cellplan.v1.IkService/SolveWorkpieces";

v1::SolveWorkpiecesRequest DemoRequest() {
  static const config::CellFile cell =
      config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml");
  v1::SolveWorkpiecesRequest req;
  *req.mutable_robot() = cell.robot;
  *req.mutable_cell() = cell.cell;
  return req;
}

// One workpiece with `poses` reachable grasp and put-down poses, each turned `symmetry` ways.
v1::SolveWorkpiecesRequest HeavyRequest(int poses, uint32_t symmetry) {
  v1::SolveWorkpiecesRequest req = DemoRequest();
  v1::WorkpieceRequest* wp = req.add_workpieces();
  *wp = ik::testing::DemoWorkpiece(0);
  wp->set_symmetry(symmetry);
  for (int k = 1; k < poses; ++k) {
    *wp->add_grasp_poses() = ik::testing::DemoWorkpiece(k % 40).grasp_poses(0);
    *wp->add_putaway_poses() = ik::testing::DemoWorkpiece(k % 40).putaway_poses(0);
  }
  return req;
}

class IkLimits : public ::testing::Test {
 protected:
  void Start(std::vector<std::string> args) {
    args.insert(args.end(), {"--workers", "1"});
    proc_ = std::make_unique<testing::ServiceProcess>(testing::ServiceProcess::OnFreePort(kBin, args));
    ASSERT_TRUE(proc_->started());
    v1::HealthResponse h;
    ASSERT_TRUE(proc_->Health("cellplan.v1.IkService", &h).ok()) << proc_->Log();
    client_ = proc_->MakeClient();
  }
  void TearDown() override {
    client_.reset();
    proc_.reset();
  }

  // Healthy, and a good two-workpiece batch answers OK within 3 s.
  void ExpectHealthyAndServing() {
    v1::HealthResponse h;
    ASSERT_TRUE(proc_->Health("cellplan.v1.IkService", &h).ok()) << proc_->Log();
    EXPECT_EQ(h.status(), v1::HealthResponse::SERVING);
    v1::SolveWorkpiecesRequest good = DemoRequest();
    *good.add_workpieces() = ik::testing::DemoWorkpiece(1);
    *good.add_workpieces() = ik::testing::DemoWorkpiece(2);
    v1::SolveWorkpiecesResponse resp;
    const Status s = client_->Call(kSolve, good, &resp, {milliseconds(3000), true});
    ASSERT_TRUE(s.ok()) << s.ToString() << "\n" << proc_->Log();
    EXPECT_EQ(resp.workpieces_size(), 2);
    EXPECT_TRUE(resp.workpieces(0).feasible());
  }

  Status Call(const v1::SolveWorkpiecesRequest& req, milliseconds deadline, double* seconds) {
    v1::SolveWorkpiecesResponse resp;
    const auto t0 = Clock::now();
    const Status s = client_->Call(kSolve, req, &resp, {deadline, true});
    *seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return s;
  }

  std::unique_ptr<testing::ServiceProcess> proc_;
  std::unique_ptr<rpc::Client> client_;
};

TEST_F(IkLimits, TwoHundredPosesTimesSymmetry360IsRefusedAtOnce) {
  ASSERT_NO_FATAL_FAILURE(Start({}));
  double secs = 0;
  const Status s = Call(HeavyRequest(200, 360), milliseconds(2000), &secs);
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_EQ(s.field, "workpieces");
  EXPECT_NE(s.message.find("144000 pose steps"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("at most 50000"), std::string::npos) << s.message;
  EXPECT_LT(secs, 1.0);
  ExpectHealthyAndServing();
}

TEST_F(IkLimits, EachCapNamesItsField) {
  ASSERT_NO_FATAL_FAILURE(Start({}));
  double secs = 0;
  v1::SolveWorkpiecesRequest sym = HeavyRequest(1, 361);
  Status s = Call(sym, milliseconds(2000), &secs);
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_EQ(s.field, "workpieces[0].symmetry");
  EXPECT_NE(s.message.find("at most 360"), std::string::npos) << s.message;
  v1::SolveWorkpiecesRequest poses = HeavyRequest(1001, 1);
  s = Call(poses, milliseconds(2000), &secs);
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_EQ(s.field, "workpieces[0].grasp_poses");
  v1::SolveWorkpiecesRequest many = DemoRequest();
  for (int i = 0; i < 1001; ++i) {
    *many.add_workpieces() = ik::testing::DemoWorkpiece(i % 40);
    many.mutable_workpieces(i)->set_id("w" + std::to_string(i));
  }
  s = Call(many, milliseconds(2000), &secs);
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_EQ(s.field, "workpieces");
  EXPECT_NE(s.message.find("at most 1000"), std::string::npos) << s.message;
  // A malformed value stays INVALID_ARGUMENT.
  v1::SolveWorkpiecesRequest nan = HeavyRequest(1, 1);
  nan.mutable_workpieces(0)->mutable_grasp_poses(0)->set_m(3, std::nan(""));
  s = Call(nan, milliseconds(2000), &secs);
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << s.ToString();
  ExpectHealthyAndServing();
}

TEST_F(IkLimits, DeadlineIsHonouredInsideOneWorkpiece) {
  ASSERT_NO_FATAL_FAILURE(Start({}));
  // 40 x 2 poses x 360 = 28800 pose steps, under the cap: seconds of work for one worker.
  double secs = 0;
  const Status s = Call(HeavyRequest(40, 360), milliseconds(300), &secs);
  EXPECT_EQ(s.code, StatusCode::kDeadlineExceeded) << s.ToString();
  EXPECT_LT(secs, 1.0);
  // The one worker is free again within a few pose steps of the deadline.
  ExpectHealthyAndServing();
}

TEST_F(IkLimits, ReplyOverThePayloadLimitStopsEarly) {
  ASSERT_NO_FATAL_FAILURE(Start({"--max-payload-mb", "1"}));
  double secs = 0;
  const Status s = Call(HeavyRequest(40, 360), milliseconds(30000), &secs);
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_EQ(s.field, "workpieces");
  EXPECT_NE(s.message.find("payload limit of 1 MiB"), std::string::npos) << s.message;
  EXPECT_LT(secs, 5.0);
  ExpectHealthyAndServing();
}

TEST_F(IkLimits, MemoryBudgetRefusesALargeReply) {
  ASSERT_NO_FATAL_FAILURE(Start({"--max-memory-mb", "8"}));
  double secs = 0;
  const Status s = Call(HeavyRequest(40, 360), milliseconds(30000), &secs);
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_NE(s.message.find("CELLPLAN_IK_MAX_MEMORY_MB"), std::string::npos) << s.message;
  EXPECT_LT(secs, 5.0);
  ExpectHealthyAndServing();
}

}  // namespace
}  // namespace cellplan
