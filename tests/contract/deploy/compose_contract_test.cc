// No Docker engine runs here, so the compose file is checked against the build instead: every
// service's command is an executable we build (and the Dockerfile ships), every environment
// variable is one that executable reads, every health probe is a real command; and each service,
// started with the compose environment (its bind address moved to loopback), passes its own probe.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "tests/e2e/process.h"
#include "tests/support/service_process.h"

namespace cellplan::e2e {
namespace {

using namespace std::chrono_literals;

const std::string kSource = CELLPLAN_SOURCE_DIR;
const std::string kBin = CELLPLAN_BIN_DIR;

// yaml-cpp keeps "<<" as a plain key; apply the merge the way compose does.
YAML::Node Merged(const YAML::Node& service) {
  YAML::Node out(YAML::NodeType::Map);
  if (service["<<"]) {
    for (const auto& kv : service["<<"]) out[kv.first.as<std::string>()] = kv.second;
  }
  for (const auto& kv : service) {
    if (kv.first.as<std::string>() != "<<") out[kv.first.as<std::string>()] = kv.second;
  }
  return out;
}

std::map<std::string, std::string> EnvFile(const std::string& path) {
  std::map<std::string, std::string> env;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find('=');
    if (eq != std::string::npos) env[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return env;
}

class Compose : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = YAML::LoadFile(kSource + "/deploy/docker-compose.yml");
    env_file_ = EnvFile(kSource + "/deploy/cellplan.env");
  }
  YAML::Node root_;
  std::map<std::string, std::string> env_file_;
};

TEST_F(Compose, HasTheFourServicesAndTheGatewayWaitsForHealthyOnes) {
  for (const char* name : {"gateway", "ik", "sequencing", "path"}) {
    EXPECT_TRUE(root_["services"][name]) << name;
  }
  const YAML::Node deps = root_["services"]["gateway"]["depends_on"];
  for (const char* name : {"ik", "sequencing", "path"}) {
    ASSERT_TRUE(deps[name]) << name;
    EXPECT_EQ(deps[name]["condition"].as<std::string>(), "service_healthy");
  }
  // Scaled services must not pin host ports (compose cannot give two replicas one host port).
  for (const char* name : {"ik", "path"}) EXPECT_FALSE(root_["services"][name]["ports"]) << name;
}

TEST_F(Compose, EveryCommandVariableAndProbeExistsInTheBuild) {
  const std::string dockerfile = ReadFile(kSource + "/deploy/Dockerfile");
  for (const auto& kv : root_["services"]) {
    const std::string name = kv.first.as<std::string>();
    SCOPED_TRACE(name);
    const YAML::Node svc = Merged(kv.second);
    const auto command = svc["command"].as<std::vector<std::string>>();
    ASSERT_FALSE(command.empty());
    const std::string exe = kBin + "/" + command[0];
    ASSERT_EQ(access(exe.c_str(), X_OK), 0) << exe << " is not built";
    EXPECT_NE(dockerfile.find("/build/bin/" + command[0]), std::string::npos)
        << "the Dockerfile does not ship " << command[0];
    const RunResult help = RunProcess({exe, "--help"}, 10s);
    ASSERT_EQ(help.exit_code, 0) << help.err;
    std::map<std::string, std::string> env = env_file_;
    for (const auto& e : svc["environment"]) env[e.first.as<std::string>()] = e.second.as<std::string>();
    // Each variable meant for this executable (by its prefix) must be one it reads.
    for (const auto& [var, value] : env) {
      const std::string prefix = var.substr(0, var.find('_', var.find('_') + 1));
      if (help.out.find(prefix + "_") == std::string::npos) continue;  // another executable's
      EXPECT_NE(help.out.find(var), std::string::npos) << command[0] << " does not read " << var;
    }
    const auto probe = svc["healthcheck"]["test"].as<std::vector<std::string>>();
    ASSERT_GE(probe.size(), 3u);
    EXPECT_EQ(probe[0], "CMD");
    ASSERT_EQ(access((kBin + "/" + probe[1]).c_str(), X_OK), 0) << probe[1];
    EXPECT_NE(dockerfile.find("/build/bin/" + probe[1]), std::string::npos);
    // The probe's port is the one the service binds and exposes.
    std::string bind_port;
    for (const auto& [var, value] : env) {
      std::smatch m;
      if (var.size() > 9 && var.compare(var.size() - 9, 9, "_ENDPOINT") == 0 &&
          std::regex_match(value, m, std::regex("tcp://0\\.0\\.0\\.0:([0-9]+)"))) {
        bind_port = m[1];
      }
    }
    ASSERT_FALSE(bind_port.empty()) << "no bind endpoint";
    EXPECT_NE(probe[3].find(":" + bind_port), std::string::npos) << probe[3];
    bool exposed = false;
    for (const char* key : {"expose", "ports"}) {
      if (!svc[key]) continue;
      for (const auto& p : svc[key]) exposed |= p.as<std::string>().find(bind_port) != std::string::npos;
    }
    EXPECT_TRUE(exposed) << "port " << bind_port << " is neither exposed nor published";
  }
}

TEST_F(Compose, EachBackendServicePassesItsOwnProbeWithTheComposeEnvironment) {
  for (const char* name : {"ik", "sequencing", "path"}) {
    SCOPED_TRACE(name);
    const YAML::Node svc = Merged(root_["services"][name]);
    const auto command = svc["command"].as<std::vector<std::string>>();
    std::map<std::string, std::string> env = env_file_;
    const std::string port = std::to_string(testing::FreePort());
    const std::string cache = MakeTempDir("cellplan-compose");
    for (const auto& e : svc["environment"]) {
      std::string value = e.second.as<std::string>();
      value = std::regex_replace(value, std::regex("tcp://0\\.0\\.0\\.0:[0-9]+"), "tcp://127.0.0.1:" + port);
      value = std::regex_replace(value, std::regex("^/var/cache/cellplan"), cache);
      env[e.first.as<std::string>()] = value;
    }
    Background service({kBin + "/" + command[0]}, env);
    auto probe = svc["healthcheck"]["test"].as<std::vector<std::string>>();
    probe.erase(probe.begin());
    probe[0] = kBin + "/" + probe[0];
    probe[2] = std::regex_replace(probe[2], std::regex(":[0-9]+$"), ":" + port);
    bool healthy = false;
    for (int i = 0; i < 100 && !healthy; ++i) {
      healthy = RunProcess(probe, 5s).exit_code == 0;
      if (!healthy) usleep(100 * 1000);
    }
    EXPECT_TRUE(healthy) << "the probe never passed";
  }
}

}  // namespace
}  // namespace cellplan::e2e
