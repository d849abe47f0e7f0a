#include "tests/support/service_process.h"

#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <sstream>
#include <thread>

#include "cellplan/v1/health.pb.h"
#include "common/rpc/client.h"

namespace cellplan::testing {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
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

ServiceProcess::ServiceProcess(const std::string& executable, const std::vector<std::string>& args,
                               const std::vector<std::string>& env) {
  Spawn(executable, args, env);
}

ServiceProcess ServiceProcess::OnFreePort(const std::string& executable,
                                          std::vector<std::string> args,
                                          const std::vector<std::string>& env) {
  ServiceProcess p;
  const int port = FreePort();
  if (port <= 0) return p;
  p.endpoint_ = "tcp://127.0.0.1:" + std::to_string(port);
  args.insert(args.begin(), {"--endpoint", p.endpoint_});
  p.Spawn(executable, args, env);
  return p;
}

void ServiceProcess::Spawn(const std::string& executable, const std::vector<std::string>& args,
                           const std::vector<std::string>& env) {
  static std::atomic<int> counter{0};
  const std::string base = executable.substr(executable.find_last_of('/') + 1);
  log_path_ = "/tmp/" + base + "-" + std::to_string(getpid()) + "-" + std::to_string(counter++) +
              ".log";
  pid_ = fork();
  if (pid_ == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the test, even if it crashes
    const int fd = open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) dup2(fd, STDERR_FILENO);
    for (const auto& e : env) putenv(const_cast<char*>(e.c_str()));
    std::vector<std::string> all{executable};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(executable.c_str(), argv.data());
    _exit(127);
  }
}

ServiceProcess::ServiceProcess(ServiceProcess&& other) noexcept
    : pid_(other.pid_),
      exit_status_(other.exit_status_),
      endpoint_(std::move(other.endpoint_)),
      log_path_(std::move(other.log_path_)) {
  other.pid_ = -1;
}

ServiceProcess::~ServiceProcess() { Kill(); }

std::string ServiceProcess::Log() const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Status ServiceProcess::WaitHealthy(const std::string& service, milliseconds timeout) {
  rpc::ClientOptions o;
  o.endpoints = {endpoint_};
  o.unavailable_after = milliseconds(300);
  rpc::Client client(o);
  const auto give_up = Clock::now() + timeout;
  Status s{StatusCode::kUnavailable, "not started", ""};
  while (Clock::now() < give_up && !Exited()) {
    v1::HealthResponse h;
    s = client.Call(service + "/Health", v1::HealthRequest(), &h, {milliseconds(500), true});
    if (s.ok()) return s;
    std::this_thread::sleep_for(milliseconds(50));
  }
  if (Exited()) s = {StatusCode::kUnavailable, "the process exited; log:\n" + Log(), ""};
  return s;
}

Status ServiceProcess::Health(const std::string& service, v1::HealthResponse* health) {
  const Status s = WaitHealthy(service);
  if (!s.ok()) return s;
  // It has just answered; the longer deadline only absorbs a loaded machine's scheduling.
  return MakeClient()->Call(service + "/Health", v1::HealthRequest(), health,
                            {milliseconds(5000), true});
}

std::unique_ptr<rpc::Client> ServiceProcess::MakeClient() const {
  rpc::ClientOptions o;
  o.endpoints = {endpoint_};
  o.unavailable_after = milliseconds(300);
  return std::make_unique<rpc::Client>(o);
}

std::optional<int> ServiceProcess::WaitExit(milliseconds timeout) {
  const auto give_up = Clock::now() + timeout;
  while (!Exited()) {
    if (Clock::now() >= give_up) return std::nullopt;
    std::this_thread::sleep_for(milliseconds(10));
  }
  return exit_status_;
}

bool ServiceProcess::Exited() {
  if (pid_ <= 0) return true;
  int status = 0;
  if (waitpid(pid_, &status, WNOHANG) == pid_) {
    exit_status_ = status;
    pid_ = -1;
    return true;
  }
  return false;
}

void ServiceProcess::Kill() {
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    exit_status_ = status;
    pid_ = -1;
  }
}

}  // namespace cellplan::testing
