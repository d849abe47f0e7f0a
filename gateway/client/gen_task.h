#pragma once
// Random tasks for the demo cell (deploy/demo/cell.yaml): workpieces lying on the tray at random
// positions and yaws, none overlapping, each going to its own fixture slot. Deterministic per seed.
#include <cstdint>
#include <string>

#include "cellplan/v1/gateway.pb.h"

namespace cellplan::client {

// How the pieces lie on the tray. kGrid: one per cell of a grid over the tray, each at a random
// yaw and place inside its cell (spread evenly, however many). kRandom (issue #15): anywhere on the
// tray at a random yaw, only kept from overlapping (6 mm gap), so some lie close enough that a
// neighbour blocks the open fingers; random packing jams early, so at most kMaxRandomLayout.
enum class TrayLayout { kGrid, kRandom };
inline constexpr int kMaxRandomLayout = 24;

struct GenTaskOptions {
  int workpieces = 10;  // 0..40 (the fixture has 40 slots); kRandom: 0..kMaxRandomLayout
  uint64_t seed = 1;
  TrayLayout layout = TrayLayout::kGrid;
};

// Throws StatusError(INVALID_ARGUMENT, "workpieces") outside 0..40 (kRandom: 0..24). Workpiece types are left
// empty: the cell's first type. Poses are in the cell frame (= the demo robot's base frame).
cellplan::v1::Task GenerateDemoTask(const GenTaskOptions& options);

// Writers for the two task formats ParseTaskYaml / ParseTaskText read back.
std::string TaskToYaml(const cellplan::v1::Task& task);
std::string TaskToText(const cellplan::v1::Task& task);

}  // namespace cellplan::client
