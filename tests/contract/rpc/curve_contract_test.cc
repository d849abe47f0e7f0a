// Contract test: CurveZMQ with a ZAP allowlist on a real server process. A client whose public
// key is listed gets answers; an unknown key and a plain (non-CURVE) client are refused during
// the handshake, and the server keeps serving the listed client afterwards.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "cellplan/v1/health.pb.h"
#include "common/rpc/client.h"
#include "common/rpc/curve.h"
#include "echo.pb.h"
#include "tests/support/service_process.h"

namespace cellplan::rpc {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

const std::string kBin = std::string(CELLPLAN_BIN_DIR) + "/cellplan-echo-server";
constexpr char kHealth[] = "cellplan.test.EchoService/Health";
constexpr char kEcho[] = "cellplan.test.EchoService/Echo";

void Write(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

class Curve : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(CurveAvailable()) << "libzmq without CURVE";
    dir_ = fs::path(::testing::TempDir()) / ("curve_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    server_ = GenerateKeyPair();
    listed_ = GenerateKeyPair();
    unknown_ = GenerateKeyPair();
    Write(dir_ / "server.key", "# server\n" + server_.secret_key + "\n");
    Write(dir_ / "server.pub", server_.public_key + "\n");
    Write(dir_ / "listed.key", listed_.secret_key + "\n");
    Write(dir_ / "unknown.key", unknown_.secret_key + "\n");
    Write(dir_ / "allow", "# clients allowed\n" + listed_.public_key + "\n");
  }
  void TearDown() override {
    proc_.reset();
    fs::remove_all(dir_);
  }

  void StartServer() {
    proc_ = std::make_unique<testing::ServiceProcess>(testing::ServiceProcess::OnFreePort(
        kBin, {"--curve-secret-key-file", (dir_ / "server.key").string(), "--curve-allow-file",
               (dir_ / "allow").string()}));
    ASSERT_TRUE(proc_->started());
  }

  std::unique_ptr<Client> ClientWith(const std::string& key_file) {
    ClientOptions o;
    o.endpoints = {proc_->endpoint()};
    o.unavailable_after = milliseconds(1500);
    if (!key_file.empty()) {
      o.curve_secret_key_file = (dir_ / key_file).string();
      o.curve_server_key_file = (dir_ / "server.pub").string();
    }
    return std::make_unique<Client>(o);
  }

  // Echo from the listed client, retried while the server starts.
  void ExpectListedClientServed() {
    auto client = ClientWith("listed.key");
    Status s;
    cellplan::test::EchoResponse out;
    cellplan::test::EchoRequest req;
    req.set_text("hello");
    for (int i = 0; i < 100; ++i) {
      s = client->Call(kEcho, req, &out, {milliseconds(2000), true});
      if (s.ok()) break;
      std::this_thread::sleep_for(milliseconds(50));
    }
    ASSERT_TRUE(s.ok()) << s.ToString() << "\n" << proc_->Log();
    EXPECT_EQ(out.text(), "hello");
    cellplan::v1::HealthResponse h;
    ASSERT_TRUE(client->Call(kHealth, cellplan::v1::HealthRequest(), &h, {milliseconds(2000), true}).ok());
    EXPECT_EQ(h.status(), cellplan::v1::HealthResponse::SERVING);
  }

  fs::path dir_;
  CurveKeyPair server_, listed_, unknown_;
  std::unique_ptr<testing::ServiceProcess> proc_;
};

TEST_F(Curve, ListedKeyWorksUnknownKeyIsRefused) {
  StartServer();
  ExpectListedClientServed();
  // An unknown key: the server's ZAP handler refuses the handshake, the call ends
  // UNAUTHENTICATED without waiting for its deadline.
  auto stranger = ClientWith("unknown.key");
  cellplan::test::EchoRequest req;
  req.set_text("let me in");
  cellplan::test::EchoResponse out;
  const auto t0 = Clock::now();
  const Status s = stranger->Call(kEcho, req, &out, {milliseconds(5000), true});
  EXPECT_EQ(s.code, StatusCode::kUnauthenticated) << s.ToString();
  EXPECT_NE(s.message.find("key not allowed"), std::string::npos) << s.message;
  EXPECT_LT(Clock::now() - t0, milliseconds(4000));
  EXPECT_TRUE(out.text().empty());
  EXPECT_NE(proc_->Log().find("CURVE client refused (key " + unknown_.public_key), std::string::npos)
      << proc_->Log();
  // A plain client gets nothing either.
  auto plain = ClientWith("");
  const Status p = plain->Call(kEcho, req, &out, {milliseconds(3000), true});
  EXPECT_FALSE(p.ok());
  EXPECT_TRUE(out.text().empty());
  // The listed client is still served.
  ExpectListedClientServed();
}

TEST_F(Curve, ABadKeyFileStopsTheServerNamingTheFile) {
  Write(dir_ / "bad.key", "not a key\n");
  proc_ = std::make_unique<testing::ServiceProcess>(testing::ServiceProcess::OnFreePort(
      kBin, {"--curve-secret-key-file", (dir_ / "bad.key").string(), "--curve-allow-file",
             (dir_ / "allow").string()}));
  const std::optional<int> st = proc_->WaitExit(milliseconds(10000));
  ASSERT_TRUE(st.has_value()) << "the server kept running with a bad key file";
  EXPECT_TRUE(WIFEXITED(*st));
  EXPECT_EQ(WEXITSTATUS(*st), 2);
  EXPECT_NE(proc_->Log().find("bad.key:1: not a 40-character Z85 key"), std::string::npos) << proc_->Log();
  // A secret key without an allow file is refused too (CURVE without an allowlist admits anyone).
  proc_ = std::make_unique<testing::ServiceProcess>(testing::ServiceProcess::OnFreePort(
      kBin, {"--curve-secret-key-file", (dir_ / "server.key").string()}));
  const std::optional<int> st2 = proc_->WaitExit(milliseconds(10000));
  ASSERT_TRUE(st2.has_value());
  EXPECT_EQ(WEXITSTATUS(*st2), 2);
  EXPECT_NE(proc_->Log().find("allow file"), std::string::npos) << proc_->Log();
}

}  // namespace
}  // namespace cellplan::rpc
