// No Docker engine runs here, so the compose file is checked against the build instead: every
// service's command is an executable we build (and the Dockerfile ships), every environment
// variable is one that executable reads, every health probe is a real command; and each service,
// started with the compose environment (its bind address moved to loopback), passes its own probe;
// and the image's package lists cover what the build links and what the installer builds with.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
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

// "1g", "768m", "512M" -> MiB.
double MiBOf(std::string v) {
  double scale = 1.0 / (1 << 20);  // plain bytes
  const char unit = static_cast<char>(std::tolower(static_cast<unsigned char>(v.back())));
  if (unit == 'k') scale = 1.0 / 1024;
  if (unit == 'm') scale = 1;
  if (unit == 'g') scale = 1024;
  if (std::isalpha(static_cast<unsigned char>(v.back()))) v.pop_back();
  return std::stod(v) * scale;
}

TEST_F(Compose, EveryServiceHasAMemLimitAndABudgetBelowIt) {
  for (const auto& kv : root_["services"]) {
    const std::string name = kv.first.as<std::string>();
    SCOPED_TRACE(name);
    const YAML::Node svc = Merged(kv.second);
    ASSERT_TRUE(svc["mem_limit"]) << "no mem_limit";
    const double limit_mib = MiBOf(svc["mem_limit"].as<std::string>());
    std::string prefix;
    for (const auto& e : svc["environment"]) {
      const std::string var = e.first.as<std::string>();
      if (var.size() > 9 && var.compare(var.size() - 9, 9, "_ENDPOINT") == 0) prefix = var.substr(0, var.size() - 9);
    }
    ASSERT_FALSE(prefix.empty());
    const YAML::Node budget = svc["environment"][prefix + "_MAX_MEMORY_MB"];
    ASSERT_TRUE(budget) << prefix << "_MAX_MEMORY_MB is not set with mem_limit";
    const double budget_mib = std::stod(budget.as<std::string>());
    EXPECT_GT(budget_mib, 0);
    // Headroom for what is not accounted (code, stacks, allocator slack).
    EXPECT_LE(budget_mib, 0.8 * limit_mib) << "budget " << budget_mib << " MiB, mem_limit " << limit_mib;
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
    // The key set the compose file mounts at /etc/cellplan/keys, made the documented way.
    const std::string keys = MakeTempDir("cellplan-compose-keys");
    ASSERT_EQ(RunProcess({kBin + "/cellplan", "keygen", "--dir", keys}, 10s).exit_code, 0);
    const auto local = [&](std::string value) {
      value = std::regex_replace(value, std::regex("tcp://0\\.0\\.0\\.0:[0-9]+"), "tcp://127.0.0.1:" + port);
      value = std::regex_replace(value, std::regex("^/var/cache/cellplan"), cache);
      return std::regex_replace(value, std::regex("^/etc/cellplan/keys"), keys);
    };
    for (const auto& e : svc["environment"]) env[e.first.as<std::string>()] = local(e.second.as<std::string>());
    Background service({kBin + "/" + command[0]}, env);
    auto probe = svc["healthcheck"]["test"].as<std::vector<std::string>>();
    probe.erase(probe.begin());
    probe[0] = kBin + "/" + probe[0];
    probe[2] = std::regex_replace(probe[2], std::regex(":[0-9]+$"), ":" + port);
    for (std::string& arg : probe) arg = local(arg);
    bool healthy = false;
    for (int i = 0; i < 100 && !healthy; ++i) {
      healthy = RunProcess(probe, 5s).exit_code == 0;
      if (!healthy) usleep(100 * 1000);
    }
    EXPECT_TRUE(healthy) << "the probe never passed";
    // CURVE is on: a probe without the keys gets no answer.
    std::vector<std::string> plain(probe.begin(), probe.begin() + 5);  // cellplan health EP --service NAME
    plain.push_back("--timeout-ms");
    plain.push_back("500");
    EXPECT_NE(RunProcess(plain, 5s).exit_code, 0) << "a plain client was served";
  }
}

// The text of one stage of the Dockerfile: from its FROM line to the next.
std::string Stage(const std::string& dockerfile, const std::string& name) {
  const auto from = dockerfile.find(" AS " + name);
  if (from == std::string::npos) return "";
  const auto next = dockerfile.find("\nFROM ", from);
  return dockerfile.substr(from, next == std::string::npos ? std::string::npos : next - from);
}

// The packages an `apt-get install` in `stage` names (words that look like Debian package names).
std::set<std::string> Installed(const std::string& stage) {
  std::set<std::string> out;
  const auto install = stage.find("apt-get install");
  if (install == std::string::npos) return out;
  const auto end = stage.find("&&", install);
  std::istringstream words(stage.substr(install, end - install));
  for (std::string w; words >> w;) {
    if (std::regex_match(w, std::regex("[a-z0-9][a-z0-9.+-]+"))) out.insert(w);
  }
  return out;
}

// The shared libraries `exe` links directly (its DT_NEEDED entries), by soname.
std::set<std::string> SonamesLinkedBy(const std::string& exe) {
  std::set<std::string> out;
  const RunResult elf = RunProcess({"/usr/bin/readelf", "-d", exe}, 10s);
  EXPECT_EQ(elf.exit_code, 0) << exe << ": " << elf.err;
  const std::regex needed("\\(NEEDED\\)[^\\[\\n]*\\[([^\\]]+)\\]");
  for (std::sregex_iterator it(elf.out.begin(), elf.out.end(), needed), end; it != end; ++it) {
    out.insert((*it)[1]);
  }
  return out;
}

// soname -> the Debian package that ships it for the build's architecture (not a lib32 twin), in
// one dpkg query ("pkg:arch: /path" lines).
std::map<std::string, std::string> PackagesShipping(const std::set<std::string>& sonames) {
  const RunResult triplet = RunProcess({"/usr/bin/gcc", "-print-multiarch"}, 10s);
  EXPECT_EQ(triplet.exit_code, 0) << triplet.err;
  const std::string dir = triplet.out.substr(0, triplet.out.find('\n'));
  std::vector<std::string> argv = {"/usr/bin/dpkg-query", "-S"};
  for (const std::string& so : sonames) argv.push_back("*/" + dir + "/" + so);
  const RunResult owners = RunProcess(argv, 60s);
  std::map<std::string, std::string> out;
  std::istringstream lines(owners.out);
  for (std::string line; std::getline(lines, line);) {
    const auto colon = line.find(": /");
    if (colon == std::string::npos) continue;
    const std::string file = line.substr(line.rfind('/') + 1);
    if (sonames.count(file)) out[file] = line.substr(0, line.find_first_of(":,"));
  }
  return out;
}

// No Docker engine builds the image here, so its package lists are checked against what the
// build really links: a library missing from the runtime stage is an image that cannot start.
TEST_F(Compose, TheRuntimeImageInstallsEveryLibraryTheExecutablesLink) {
  if (access("/usr/bin/dpkg-query", X_OK) != 0) GTEST_SKIP() << "not a Debian system: no dpkg-query";
  const std::string dockerfile = ReadFile(kSource + "/deploy/Dockerfile");
  const std::set<std::string> runtime = Installed(Stage(dockerfile, "runtime"));
  ASSERT_FALSE(runtime.empty()) << "no apt-get install in the Dockerfile's runtime stage";
  // In every Debian image already.
  const std::set<std::string> base = {"libc6", "libstdc++6", "libgcc-s1"};
  std::map<std::string, std::set<std::string>> linked_by;  // soname -> executables
  for (const char* exe : {"cellplan-ik", "cellplan-seq", "cellplan-path", "cellplan-gateway", "cellplan"}) {
    for (const std::string& so : SonamesLinkedBy(kBin + "/" + exe)) linked_by[so].insert(exe);
  }
  ASSERT_FALSE(linked_by.empty()) << "readelf found no shared library";
  std::set<std::string> sonames;
  for (const auto& [so, exes] : linked_by) sonames.insert(so);
  const std::map<std::string, std::string> package = PackagesShipping(sonames);
  for (const auto& [so, exes] : linked_by) {
    const auto pkg = package.find(so);
    if (pkg == package.end()) {
      ADD_FAILURE() << *exes.begin() << " links " << so << ", which no Debian package ships";
      continue;
    }
    if (base.count(pkg->second)) continue;
    EXPECT_TRUE(runtime.count(pkg->second)) << *exes.begin() << " links " << so << " of "
                                            << pkg->second << ", which the runtime stage does not install";
  }
}

// The build stage installs what the project's own installer (cellplan.sh) installs to build,
// tests, benchmarks and the viewer's headless test aside.
TEST_F(Compose, TheBuildImageInstallsEveryBuildPackageOfTheInstaller) {
  const std::string dockerfile = ReadFile(kSource + "/deploy/Dockerfile");
  const std::set<std::string> build = Installed(Stage(dockerfile, "build"));
  ASSERT_FALSE(build.empty()) << "no apt-get install in the Dockerfile's build stage";
  const std::string script = ReadFile(kSource + "/cellplan.sh");
  const auto open = script.find("PACKAGES=(");
  ASSERT_NE(open, std::string::npos) << "cellplan.sh has no PACKAGES list";
  std::istringstream words(script.substr(open + 10, script.find(')', open) - open - 10));
  const std::set<std::string> not_for_the_image = {"libgtest-dev", "libgmock-dev", "libbenchmark-dev",
                                                   "python3", "python3-yaml", "chromium"};
  for (std::string w; words >> w;) {
    if (not_for_the_image.count(w)) continue;
    EXPECT_TRUE(build.count(w)) << "cellplan.sh installs " << w << " to build, the Dockerfile does not";
  }
}

}  // namespace
}  // namespace cellplan::e2e
