// Contract test: cellplan-seq's budget rule, size caps, deadline and memory budget over a real
// socket. Each case asserts the exact status code, a prompt answer, and that the service is
// healthy and answers a good request right after (one worker: a service still busy with the
// refused work could not).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "cellplan/v1/health.pb.h"
#include "cellplan/v1/sequencing.pb.h"
#include "common/rpc/client.h"
#include "tests/support/service_process.h"

namespace cellplan {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

const std::string kBin = std::string(CELLPLAN_BIN_DIR) + "/cellplan-seq";
constexpr char kSequence[] = "cellplan.v1.SequencingService/Sequence";

// `n` workpieces with `grasps` and `puts` random UR5-like candidates each (fixed seed).
v1::SequenceRequest RandomRequest(int n, int grasps, int puts) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  auto config = [&](v1::JointConfig* c) {
    for (int j = 0; j < 6; ++j) c->add_q(u(rng));
  };
  v1::SequenceRequest r;
  config(r.mutable_start());
  config(r.mutable_end());
  for (int j = 0; j < 6; ++j) {
    r.add_v_max(M_PI);
    r.add_a_max(M_PI);
  }
  for (int i = 0; i < n; ++i) {
    auto* w = r.add_workpieces();
    w->set_id("w" + std::to_string(i));
    for (int k = 0; k < grasps; ++k) config(w->add_grasp());
    for (int k = 0; k < puts; ++k) config(w->add_putaway());
  }
  return r;
}

class SeqLimits : public ::testing::Test {
 protected:
  void Start(std::vector<std::string> args = {}) {
    args.insert(args.end(), {"--workers", "1"});
    proc_ = std::make_unique<testing::ServiceProcess>(testing::ServiceProcess::OnFreePort(kBin, args));
    ASSERT_TRUE(proc_->started());
    v1::HealthResponse h;
    ASSERT_TRUE(proc_->Health("cellplan.v1.SequencingService", &h).ok()) << proc_->Log();
    client_ = proc_->MakeClient();
  }
  void TearDown() override {
    client_.reset();
    proc_.reset();
  }
  Status Call(const v1::SequenceRequest& req, milliseconds deadline, double* seconds,
              v1::SequenceResponse* resp = nullptr) {
    v1::SequenceResponse local;
    const auto t0 = Clock::now();
    const Status s = client_->Call(kSequence, req, resp ? resp : &local, {deadline, true});
    *seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return s;
  }
  void ExpectHealthyAndServing() {
    v1::HealthResponse h;
    ASSERT_TRUE(proc_->Health("cellplan.v1.SequencingService", &h).ok()) << proc_->Log();
    EXPECT_EQ(h.status(), v1::HealthResponse::SERVING);
    double secs = 0;
    v1::SequenceResponse resp;
    const Status s = Call(RandomRequest(5, 2, 2), milliseconds(3000), &secs, &resp);
    ASSERT_TRUE(s.ok()) << s.ToString() << "\n" << proc_->Log();
    EXPECT_EQ(resp.order_size(), 5);
  }

  std::unique_ptr<testing::ServiceProcess> proc_;
  std::unique_ptr<rpc::Client> client_;
};

TEST_F(SeqLimits, BadBudgetsAreInvalidArgumentNamingTheMaximum) {
  ASSERT_NO_FATAL_FAILURE(Start());
  for (double b : {std::nan(""), std::numeric_limits<double>::infinity(), -1.0, 1e300, 600001.0}) {
    SCOPED_TRACE(b);
    v1::SequenceRequest r = RandomRequest(3, 1, 1);
    r.set_time_budget_ms(b);
    double secs = 0;
    const Status s = Call(r, milliseconds(3000), &secs);
    EXPECT_EQ(s.code, StatusCode::kInvalidArgument) << s.ToString();
    EXPECT_EQ(s.field, "time_budget_ms");
    EXPECT_NE(s.message.find("600000"), std::string::npos) << s.message;
  }
  v1::SequenceRequest max = RandomRequest(3, 1, 1);
  max.set_time_budget_ms(600000);  // the maximum itself is fine (the deadline still bounds it)
  double secs = 0;
  EXPECT_TRUE(Call(max, milliseconds(3000), &secs).ok());
  ExpectHealthyAndServing();
}

TEST_F(SeqLimits, FiveAndTenThousandWorkpiecesAreRefusedAtOnce) {
  ASSERT_NO_FATAL_FAILURE(Start());
  for (int n : {5000, 10000}) {
    SCOPED_TRACE(n);
    double secs = 0;
    const Status s = Call(RandomRequest(n, 1, 1), milliseconds(5000), &secs);
    EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
    EXPECT_EQ(s.field, "workpieces");
    EXPECT_NE(s.message.find("at most 1000"), std::string::npos) << s.message;
    EXPECT_LT(secs, 2.0);
  }
  ExpectHealthyAndServing();
}

TEST_F(SeqLimits, MatrixAndCandidateCapsNameTheirField) {
  ASSERT_NO_FATAL_FAILURE(Start());
  double secs = 0;
  // 900 x 5 = 4500 put-down candidates: the matrix side is capped at 4000.
  Status s = Call(RandomRequest(900, 1, 5), milliseconds(5000), &secs);
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_EQ(s.field, "workpieces");
  EXPECT_NE(s.message.find("at most 4000"), std::string::npos) << s.message;
  s = Call(RandomRequest(1, 1025, 1), milliseconds(5000), &secs);
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_EQ(s.field, "workpieces[0].grasp");
  ExpectHealthyAndServing();
}

TEST_F(SeqLimits, DeadlineHoldsWhileTheCostMatrixIsFilled) {
  ASSERT_NO_FATAL_FAILURE(Start());
  // 1000 x 2 put-downs x 20 grasps: under every cap, but the matrix alone takes longer than 50 ms.
  double secs = 0;
  const Status s = Call(RandomRequest(1000, 20, 2), milliseconds(50), &secs);
  EXPECT_EQ(s.code, StatusCode::kDeadlineExceeded) << s.ToString();
  EXPECT_LT(secs, 1.0);
  ExpectHealthyAndServing();
}

TEST_F(SeqLimits, MemoryBudgetRefusesTheCostMatrix) {
  ASSERT_NO_FATAL_FAILURE(Start({"--max-memory-mb", "16"}));
  // 2000 put-down candidates: about 40 MB of cost matrix, over a 16 MiB budget.
  double secs = 0;
  const Status s = Call(RandomRequest(1000, 1, 2), milliseconds(5000), &secs);
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_NE(s.message.find("cost matrix"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("CELLPLAN_SEQ_MAX_MEMORY_MB"), std::string::npos) << s.message;
  EXPECT_LT(secs, 2.0);
  ExpectHealthyAndServing();
}

TEST_F(SeqLimits, MemoryBudgetFromTheEnvironment) {
  proc_ = std::make_unique<testing::ServiceProcess>(testing::ServiceProcess::OnFreePort(
      kBin, {"--workers", "1"}, {"CELLPLAN_SEQ_MAX_MEMORY_MB=16"}));
  ASSERT_TRUE(proc_->started());
  v1::HealthResponse h;
  ASSERT_TRUE(proc_->Health("cellplan.v1.SequencingService", &h).ok()) << proc_->Log();
  client_ = proc_->MakeClient();
  double secs = 0;
  const Status s = Call(RandomRequest(1000, 1, 2), milliseconds(5000), &secs);
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted) << s.ToString();
  ExpectHealthyAndServing();
}

}  // namespace
}  // namespace cellplan
