#include "tests/e2e/cluster.h"

#include <signal.h>
#include <unistd.h>

#include <fstream>
#include <map>
#include "common/config/cell_file.h"
#include "tests/support/roadmap_wait.h"

namespace cellplan::e2e {

std::string BinDir() { return CELLPLAN_BIN_DIR; }
std::string SourceDir() { return CELLPLAN_SOURCE_DIR; }

namespace {

std::map<std::string, std::string> LaunchEnv(const std::string& run_dir, int port_base,
                                             const std::map<std::string, std::string>& extra) {
  std::map<std::string, std::string> env = extra;
  env.merge(std::map<std::string, std::string>{{"CELLPLAN_BIN_DIR", BinDir()},
          {"CELLPLAN_RUN_DIR", run_dir},
          {"CELLPLAN_PORT_BASE", std::to_string(port_base)},
          // Roadmaps persist across test processes: built once per cell, loaded afterwards.
          {"CELLPLAN_PATH_CACHE_DIR_LOCAL", BinDir() + "/../e2e-roadmap-cache"},
          {"CELLPLAN_HEALTH_TIMEOUT_S", "60"}});
  return env;
}

}  // namespace

Cluster::Cluster(const std::string& replicas, const std::map<std::string, std::string>& env) : env_(env) {
  run_dir_ = MakeTempDir("cellplan-e2e");
  // A port range per test process; 100 ports each, clear of the kernel's ephemeral range.
  port_base_ = 20000 + static_cast<int>(getpid() % 100) * 100;
  std::vector<std::string> argv{SourceDir() + "/deploy/launch.sh", "up"};
  if (!replicas.empty()) {
    argv.push_back("--replicas");
    argv.push_back(replicas);
  }
  const RunResult r = RunProcess(argv, std::chrono::seconds(120), LaunchEnv(run_dir_, port_base_, env_));
  launch_log_ = r.out + r.err;
  started_ = r.exit_code == 0;
}

Cluster::~Cluster() {
  RunProcess({SourceDir() + "/deploy/launch.sh", "down"}, std::chrono::seconds(30),
      LaunchEnv(run_dir_, port_base_, env_));
}

std::string Cluster::gateway() const { return "tcp://127.0.0.1:" + std::to_string(port_base_); }

std::string Cluster::endpoint(const std::string& name) const {
  auto replica = [&](const std::string& prefix, int offset) {
    const int i = std::stoi(name.substr(prefix.size()));
    return "tcp://127.0.0.1:" + std::to_string(port_base_ + offset + 10 * i);
  };
  if (name == "gateway") return gateway();
  if (name == "seq") return "tcp://127.0.0.1:" + std::to_string(port_base_ + 2);
  if (name.rfind("ik-", 0) == 0) return replica("ik-", 1);
  if (name.rfind("path-", 0) == 0) return replica("path-", 3);
  return "";
}

bool Cluster::WaitRoadmapsBuilt(std::chrono::milliseconds timeout, const std::string& cell_file) const {
  const config::CellFile cell =
      config::LoadCellFile(cell_file.empty() ? SourceDir() + "/deploy/demo/cell.yaml" : cell_file);
  return testing::WaitRoadmapsBuilt(endpoint("path-0"), cell.robot, cell.cell, timeout);
}

int Cluster::pid(const std::string& name) const {
  std::ifstream in(run_dir_ + "/" + name + ".pid");
  int pid = -1;
  in >> pid;
  return pid;
}

RunResult Cluster::Client(std::vector<std::string> args, std::chrono::milliseconds timeout) const {
  std::vector<std::string> argv{BinDir() + "/cellplan"};
  const bool is_plan = !args.empty() && args[0] == "plan";
  argv.insert(argv.end(), args.begin(), args.end());
  if (is_plan) {
    argv.push_back("--gateway");
    argv.push_back(gateway());
  }
  return RunProcess(argv, timeout);
}

bool Cluster::Restart(const std::string& name) {
  static const std::map<std::string, std::pair<std::string, std::string>> kExe{
      {"ik", {"cellplan-ik", "CELLPLAN_IK_ENDPOINT"}},
      {"seq", {"cellplan-seq", "CELLPLAN_SEQ_ENDPOINT"}},
      {"path", {"cellplan-path", "CELLPLAN_PATH_ENDPOINT"}}};
  const std::string kind = name.substr(0, name.find('-'));
  const auto it = kExe.find(kind);
  if (it == kExe.end()) return false;
  const std::string ep = endpoint(name);
  // Start through a shell so the new process outlives this call and writes the launcher's pid file.
  std::string extra;  // the cluster's own environment (e.g. its roadmap size), as at launch
  for (const auto& [k, v] : env_) extra += k + "='" + v + "' ";
  const std::string cmd = extra + it->second.second + "=" + ep + " CELLPLAN_PATH_CACHE_DIR=" + BinDir() +
                          "/../e2e-roadmap-cache nohup " + BinDir() + "/" + it->second.first +
                          " >>" + run_dir_ + "/" + name + ".log 2>&1 & echo $! >" + run_dir_ +
                          "/" + name + ".pid";
  if (RunProcess({"/bin/sh", "-c", cmd}, std::chrono::seconds(10)).exit_code != 0) return false;
  const std::string service = kind == "ik"    ? "cellplan.v1.IkService"
                              : kind == "seq" ? "cellplan.v1.SequencingService"
                                              : "cellplan.v1.PathService";
  for (int i = 0; i < 300; ++i) {
    if (RunProcess({BinDir() + "/cellplan", "health", ep, "--service", service}, std::chrono::seconds(5))
            .exit_code == 0)
      return true;
    usleep(100 * 1000);
  }
  return false;
}

}  // namespace cellplan::e2e
