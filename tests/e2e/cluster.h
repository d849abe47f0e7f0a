#pragma once
// Every cellplan process started on loopback through the real launcher (deploy/launch.sh), on a
// port range of its own so tests can run side by side; stopped on destruction.
#include <chrono>
#include <map>
#include <string>

#include "tests/e2e/process.h"

namespace cellplan::e2e {

class Cluster {
 public:
  // `replicas` as deploy/launch.sh takes it, e.g. "path=3" (empty: one of each). `env`: more of
  // the launcher's environment (deploy/cellplan.env names), e.g. another warm cell.
  explicit Cluster(const std::string& replicas = "", const std::map<std::string, std::string>& env = {});
  ~Cluster();
  Cluster(const Cluster&) = delete;
  Cluster& operator=(const Cluster&) = delete;

  bool started() const { return started_; }
  const std::string& launch_log() const { return launch_log_; }
  std::string gateway() const;                       // tcp://127.0.0.1:<base>
  std::string endpoint(const std::string& name) const;  // "ik-0", "seq", "path-1", "gateway"
  int pid(const std::string& name) const;             // from the launcher's pid file
  const std::string& run_dir() const { return run_dir_; }
  int port_base() const { return port_base_; }

  // Runs build/bin/cellplan with the arguments (gateway flag added for "plan").
  RunResult Client(std::vector<std::string> args,
                   std::chrono::milliseconds timeout = std::chrono::seconds(60)) const;

  // Restarts one process with the launcher's environment (after a kill), waiting until healthy.
  bool Restart(const std::string& name);

  // Waits until path-0 has built (or loaded) every roadmap of the demo cell, which it starts at
  // start-up; plans made meanwhile are valid but depend on how far the build has got. With
  // `cell_file`: that cell's roadmaps (built on this request if no cache file has them).
  bool WaitRoadmapsBuilt(std::chrono::milliseconds timeout = std::chrono::minutes(3),
                         const std::string& cell_file = "") const;

 private:
  std::string run_dir_;
  int port_base_ = 0;
  bool started_ = false;
  std::string launch_log_;
  std::map<std::string, std::string> env_;
};

std::string BinDir();
std::string SourceDir();

}  // namespace cellplan::e2e
