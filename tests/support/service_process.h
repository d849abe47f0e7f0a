#pragma once
// A real service executable started by a contract test: on a free loopback port, stderr to a log
// file, killed with the test (PR_SET_PDEATHSIG) and in the destructor.
#include <sys/types.h>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cellplan/v1/health.pb.h"
#include "common/rpc/client.h"
#include "common/status/status.h"

namespace cellplan::testing {

// A TCP port on 127.0.0.1 that was free a moment ago; -1 if none could be had.
int FreePort();

class ServiceProcess {
 public:
  // Starts `executable` (a path) with `args`; `env` holds NAME=VALUE entries added to its
  // environment. Check started() before use.
  ServiceProcess(const std::string& executable, const std::vector<std::string>& args,
                 const std::vector<std::string>& env = {});
  // Starts it with "--endpoint tcp://127.0.0.1:<free port>" in front of `args`.
  static ServiceProcess OnFreePort(const std::string& executable, std::vector<std::string> args = {},
                                   const std::vector<std::string>& env = {});
  ~ServiceProcess();
  ServiceProcess(ServiceProcess&& other) noexcept;
  ServiceProcess& operator=(ServiceProcess&&) = delete;
  ServiceProcess(const ServiceProcess&) = delete;

  bool started() const { return pid_ > 0 || exit_status_.has_value(); }
  pid_t pid() const { return pid_; }
  const std::string& endpoint() const { return endpoint_; }
  std::string Log() const;

  // Polls "<service>/Health" until it answers OK, the process exits, or `timeout` passes (long:
  // only a failing start waits it out, and a loaded machine may start a service slowly).
  Status WaitHealthy(const std::string& service,
                     std::chrono::milliseconds timeout = std::chrono::seconds(30));
  // WaitHealthy, then the Health answer itself.
  Status Health(const std::string& service, cellplan::v1::HealthResponse* health);
  // A client of this process that gives up on it quickly (300 ms without a connection).
  std::unique_ptr<rpc::Client> MakeClient() const;
  // The raw wait status once the process has exited within `timeout`; nullopt while it runs.
  std::optional<int> WaitExit(std::chrono::milliseconds timeout);
  bool Exited();
  void Kill();

 private:
  ServiceProcess() = default;
  void Spawn(const std::string& executable, const std::vector<std::string>& args,
             const std::vector<std::string>& env);

  pid_t pid_ = -1;
  std::optional<int> exit_status_;
  std::string endpoint_;
  std::string log_path_;
};

}  // namespace cellplan::testing
