// Contract test: the real cellplan-ik process on a free port: Health, a demo-cell batch with an
// unreachable workpiece, and a malformed pose (INVALID_ARGUMENT naming the field).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "cellplan/v1/health.pb.h"
#include "cellplan/v1/ik.pb.h"
#include "common/config/cell_file.h"
#include "common/rpc/client.h"
#include "tests/unit/ik/demo_workpieces.h"

namespace cellplan {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

const std::string kBin = std::string(CELLPLAN_BIN_DIR) + "/cellplan-ik";
constexpr char kHealth[] = "cellplan.v1.IkService/Health";
constexpr char kSolve[] = "cellplan.v1.IkService/SolveWorkpieces";

int FreePort() {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return -1;
  }
  socklen_t len = sizeof addr;
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  close(fd);
  return ntohs(addr.sin_port);
}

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
    const int port = FreePort();
    ASSERT_GT(port, 0);
    endpoint_ = "tcp://127.0.0.1:" + std::to_string(port);
    log_ = ::testing::TempDir() + "cellplan-ik-" + std::to_string(getpid()) + ".log";
    pid_ = fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      int fd = open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) dup2(fd, STDERR_FILENO);
      execl(kBin.c_str(), kBin.c_str(), "--endpoint", endpoint_.c_str(), "--workers", "2",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    rpc::ClientOptions o;
    o.endpoints = {endpoint_};
    o.unavailable_after = milliseconds(300);
    client_ = std::make_unique<rpc::Client>(o);
  }

  void TearDown() override {
    client_.reset();
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }

  Status WaitHealthy(v1::HealthResponse* h) {
    const auto give_up = Clock::now() + std::chrono::seconds(10);
    Status s;
    while (Clock::now() < give_up) {
      s = client_->Call(kHealth, v1::HealthRequest(), h, {milliseconds(500), true});
      if (s.ok()) return s;
      std::this_thread::sleep_for(milliseconds(50));
    }
    return s;
  }

  std::string Log() const {
    std::ifstream in(log_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  pid_t pid_ = -1;
  std::string endpoint_, log_;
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

}  // namespace
}  // namespace cellplan
