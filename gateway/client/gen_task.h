#pragma once
// Random tasks for the demo cell (deploy/demo/cell.yaml): workpieces lying on the tray at random
// positions and yaws, none overlapping, each going to its own fixture slot. Deterministic per seed.
#include <cstdint>
#include <string>

#include "cellplan/v1/gateway.pb.h"

namespace cellplan::client {

struct GenTaskOptions {
  int workpieces = 10;  // 0..40 (the fixture has 40 slots)
  uint64_t seed = 1;
};

// Throws StatusError(INVALID_ARGUMENT, "workpieces") outside 0..40. Workpiece types are left
// empty: the cell's first type. Poses are in the cell frame (= the demo robot's base frame).
cellplan::v1::Task GenerateDemoTask(const GenTaskOptions& options);

// Writers for the two task formats ParseTaskYaml / ParseTaskText read back.
std::string TaskToYaml(const cellplan::v1::Task& task);
std::string TaskToText(const cellplan::v1::Task& task);

}  // namespace cellplan::client
