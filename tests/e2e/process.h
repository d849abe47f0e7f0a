#pragma once
// Running the real executables from a test: spawn with arguments and environment, wait with a
// timeout (then SIGKILL), capture stdout and stderr.
#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace cellplan::e2e {

struct RunResult {
  int exit_code = -1;  // -1 when killed by a signal or timed out
  bool timed_out = false;
  std::string out;
  std::string err;
};

// Runs `argv` (argv[0] is a path) to completion, at most `timeout`. `env` adds to the environment.
RunResult RunProcess(const std::vector<std::string>& argv, std::chrono::milliseconds timeout,
              const std::map<std::string, std::string>& env = {}, const std::string& stdin_text = "");

// A process left running in the background (killed with SIGKILL on destruction if still alive).
class Background {
 public:
  Background(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env);
  ~Background();
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;
  int pid() const { return pid_; }
  // Waits at most `timeout`; returns the exit code, or -1 if it did not end (or ended by a signal).
  int Wait(std::chrono::milliseconds timeout);
  std::string ReadStdout() const;

 private:
  int pid_ = -1;
  std::string out_path_;
  bool reaped_ = false;
};

std::string ReadFile(const std::string& path);
void WriteFile(const std::string& path, const std::string& text);
std::string MakeTempDir(const std::string& prefix);

}  // namespace cellplan::e2e
