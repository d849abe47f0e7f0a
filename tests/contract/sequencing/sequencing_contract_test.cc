// Contract test: the real cellplan-seq process, served over ZeroMQ and in its offline modes.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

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

void AddConfig(v1::JointConfig* c, std::initializer_list<double> q) {
  for (double x : q) c->add_q(x);
}

v1::SequenceRequest SmallRequest() {
  v1::SequenceRequest r;
  AddConfig(r.mutable_start(), {0, 0, 0, 0, 0, 0});
  AddConfig(r.mutable_end(), {0, 0, 0, 0, 0, 0});
  for (int j = 0; j < 6; ++j) {
    r.add_v_max(M_PI);
    r.add_a_max(M_PI);
  }
  for (int i = 0; i < 4; ++i) {
    auto* w = r.add_workpieces();
    w->set_id("p" + std::to_string(i));
    AddConfig(w->add_grasp(), {0.3 * i, 0.1, 0, 0, 0, 0});
    AddConfig(w->add_grasp(), {-0.3 * i, 0.2, 0, 0, 0, 0});
    AddConfig(w->add_putaway(), {1.0, -0.5 * i, 0, 0, 0, 0});
    AddConfig(w->add_putaway(), {-1.0, 0.5 * i, 0.2, 0, 0, 0});
  }
  auto* p = r.add_precedence();
  p->set_before("p3");
  p->set_after("p0");
  r.set_grasp_dwell_s(0.2);
  r.set_putaway_dwell_s(0.3);
  return r;
}

class SeqProcess : public ::testing::Test {
 protected:
  void TearDown() override {
    client_.reset();
    proc_.reset();
  }

  void Start() {
    proc_ = std::make_unique<testing::ServiceProcess>(
        testing::ServiceProcess::OnFreePort(kBin, {"--workers", "2"}));
    ASSERT_TRUE(proc_->started());
    client_ = proc_->MakeClient();
  }

  Status Health(v1::HealthResponse* h) {
    return proc_->Health("cellplan.v1.SequencingService", h);
  }

  std::string Log() const { return proc_->Log(); }

  std::unique_ptr<testing::ServiceProcess> proc_;
  std::unique_ptr<rpc::Client> client_;
};

TEST_F(SeqProcess, HealthThenSequenceThenBadRequest) {
  ASSERT_NO_FATAL_FAILURE(Start());
  v1::HealthResponse h;
  ASSERT_TRUE(Health(&h).ok()) << Log();
  EXPECT_EQ(h.status(), v1::HealthResponse::SERVING);

  v1::SequenceResponse resp;
  const Status s = client_->Call(kSequence, SmallRequest(), &resp, {milliseconds(5000), true});
  ASSERT_TRUE(s.ok()) << s.ToString() << "\n" << Log();
  ASSERT_EQ(resp.order_size(), 4);
  ASSERT_EQ(resp.grasp_index_size(), 4);
  ASSERT_EQ(resp.putaway_index_size(), 4);
  EXPECT_TRUE(resp.proven_optimal());
  EXPECT_EQ(resp.stats().solver(), "exact-dp");
  EXPECT_GT(resp.motion_time_s(), 4 * 0.5);  // at least the dwell
  int pos0 = -1, pos3 = -1;
  for (int k = 0; k < 4; ++k) {
    if (resp.order(k) == "p0") pos0 = k;
    if (resp.order(k) == "p3") pos3 = k;
  }
  EXPECT_LT(pos3, pos0);  // precedence p3 before p0

  v1::SequenceRequest bad = SmallRequest();
  bad.mutable_workpieces(2)->clear_grasp();
  const Status b = client_->Call(kSequence, bad, &resp, {milliseconds(5000), true});
  EXPECT_EQ(b.code, StatusCode::kInvalidArgument) << b.ToString();
  EXPECT_EQ(b.field, "workpieces[2].grasp");
  EXPECT_NE(b.message.find("no candidate configuration"), std::string::npos);

  v1::SequenceRequest cyc = SmallRequest();
  auto* p = cyc.add_precedence();
  p->set_before("p0");
  p->set_after("p3");
  const Status c = client_->Call(kSequence, cyc, &resp, {milliseconds(5000), true});
  EXPECT_EQ(c.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(c.field, "precedence");
  EXPECT_NE(c.message.find("p3"), std::string::npos);
}

// Runs the executable, returns (exit code, stdout); stderr goes to *err.
int RunCli(const std::string& args, std::string* out, std::string* err) {
  const std::string err_path = ::testing::TempDir() + "seq-cli-" + std::to_string(getpid()) + ".err";
  FILE* f = popen((kBin + " " + args + " 2>" + err_path).c_str(), "r");
  if (!f) return -1;
  char buf[4096];
  out->clear();
  while (size_t n = fread(buf, 1, sizeof buf, f)) out->append(buf, n);
  const int status = pclose(f);
  std::ifstream in(err_path);
  std::stringstream ss;
  ss << in.rdbuf();
  *err = ss.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string ReadFileText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + std::to_string(getpid()) + "-" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(SeqCli, SolvesJsonInstance) {
  const std::string path = WriteTemp("inst.json", R"({
    "start": [0,0,0,0,0,0], "end": [0,0,0,0,0,0], "v_max": 3.14159, "a_max": 3.14159, "dwell_s": 0.1,
    "workpieces": [{"id": "a", "grasp": [[1,0,0,0,0,0]], "putaway": [[1,1,0,0,0,0],[2,1,0,0,0,0]]},
                   {"id": "b", "grasp": [[0,1,0,0,0,0]], "putaway": [[0,2,0,0,0,0]]}],
    "precedence": [["b", "a"]]})");
  std::string out, err;
  ASSERT_EQ(RunCli("--solve " + path, &out, &err), 0) << err;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["order"], nlohmann::json({"b", "a"}));
  EXPECT_EQ(j["putaway_index"][1], 0);
  EXPECT_TRUE(j["proven_optimal"].get<bool>());
  EXPECT_GT(j["motion_time_s"].get<double>(), 0.4);
  EXPECT_TRUE(j.contains("solve_ms"));
}

TEST(SeqCli, BadJsonNamesFieldAndExits2) {
  const std::string path = WriteTemp("bad.json", R"({
    "start": [0,0,0,0,0,0], "end": [0,0,0,0,0,0], "v_max": 3.14, "a_max": 3.14,
    "workpieces": [{"id": "a", "grasp": [[1,0,0,0,0,0]], "putaway": [[1,1,0,0,0,0]]},
                   {"id": "b", "grasp": [[0,1,0,0,0]], "putaway": [[0,2,0,0,0,0]]}]})");
  std::string out, err;
  EXPECT_EQ(RunCli("--solve " + path, &out, &err), 2);
  EXPECT_NE(err.find("workpieces[1].grasp[0]"), std::string::npos) << err;
}

TEST(SeqCli, SolvesGtspFileAndRejectsBadOne) {
  std::string out, err;
  ASSERT_EQ(RunCli(std::string("--solve-gtsp ") + CELLPLAN_SOURCE_DIR + "/tests/data/gtsplib/4br17.gtsp", &out, &err), 0) << err;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["cost"].get<double>(), 31);
  EXPECT_EQ(j["tour"].size(), 4u);
  const std::string bad = WriteTemp("bad.gtsp", "TYPE : GTSP\nDIMENSION : 2\nGTSP_SETS : 1\nEDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 0 zz\n");
  EXPECT_EQ(RunCli("--solve-gtsp " + bad, &out, &err), 2);
  EXPECT_NE(err.find("bad.gtsp:7"), std::string::npos) << err;
}

}  // namespace
}  // namespace cellplan

namespace cellplan {
namespace {

TEST(SeqCli, HelpNamesTheOfflineModesAndTheLimits) {
  std::string out, err;
  ASSERT_EQ(RunCli("--help", &out, &err), 0) << err;
  EXPECT_NE(out.find("--solve instance.json"), std::string::npos) << out;
  EXPECT_NE(out.find("--solve-gtsp file.gtsp"), std::string::npos) << out;
  EXPECT_NE(out.find("CELLPLAN_SEQ_MAX_MEMORY_MB"), std::string::npos) << out;
}

TEST(SeqCli, GtspHeaderFormsOfTheReferenceReaderAreAccepted) {
  // 4br17 with its TYPE line written without a colon, and with a remark after the value.
  std::string text = ReadFileText(std::string(CELLPLAN_SOURCE_DIR) + "/tests/data/gtsplib/4br17.gtsp");
  const size_t at = text.find("TYPE : AGTSP");
  ASSERT_NE(at, std::string::npos);
  for (const char* form : {"TYPE  AGTSP", "TYPE : AGTSP (M.~Hofmeister)"}) {
    SCOPED_TRACE(form);
    std::string variant = text;
    variant.replace(at, 12, form);
    const std::string path = WriteTemp("form.gtsp", variant);
    std::string out, err;
    ASSERT_EQ(RunCli("--solve-gtsp " + path, &out, &err), 0) << err;
    EXPECT_EQ(nlohmann::json::parse(out)["cost"].get<double>(), 31);
  }
  std::string out, err;
  const std::string bad = WriteTemp("bad-type.gtsp", "NAME x\nTYPE  CVRP\n");
  EXPECT_EQ(RunCli("--solve-gtsp " + bad, &out, &err), 2);
  EXPECT_NE(err.find("bad-type.gtsp:2"), std::string::npos) << err;
  // The offline budget follows the one rule too.
  EXPECT_EQ(RunCli("--solve-gtsp " + bad + " --time-budget-ms 1e300", &out, &err), 2);
  EXPECT_NE(err.find("--time-budget-ms"), std::string::npos) << err;
}

}  // namespace
}  // namespace cellplan
