#pragma once
// The progress of `cellplan plan` as the gateway streams it: a progress bar on a terminal, plain
// log lines otherwise (both on stderr).
#include <chrono>
#include <cstdint>
#include <string>

#include "cellplan/v1/gateway.pb.h"

namespace cellplan::client::cli {

class Progress {
 public:
  Progress();
  void On(const v1::PlanEvent& e);
  void Done();  // ends the bar's line

 private:
  void Log(const std::string& line);
  void Bar();
  const bool tty_;
  const std::chrono::steady_clock::time_point t0_;
  uint32_t segments_ = 0, count_ = 0, ik_ = 0;
  bool bar_shown_ = false;
};

}  // namespace cellplan::client::cli
