#include "gateway/client/gen_task.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <random>
#include <vector>

#include "common/status/status.h"
#include "gateway/pose_math.h"

namespace cellplan::client {
namespace {

// Demo-cell geometry (issue 3), metres.
constexpr double kTrayCx = 0.38, kTrayCy = -0.30, kTrayW = 0.48, kTrayH = 0.41;
constexpr double kTrayMargin = 0.01;  // keep clear of the tray rim
constexpr double kBoxW = 0.05, kBoxH = 0.03;
// Finger clearance (issue #15: the other pieces are obstacles). A piece's footprint is its box
// and the fingers around it at gripper.release_width (0.05, fingers 0.01 thick and 0.0225 wide,
// along the tool y axis), grown by kClear on every side: footprints apart keep 2 kClear between a
// finger and a neighbour, above the cell's 0.005 m safety margin.
constexpr double kFingerHalfX = 0.01125, kFingerOuterY = 0.035;
constexpr double kClear = 0.003;
// The random layout keeps only the boxes apart, by this gap: open fingers may then reach a
// neighbour, the dense case where grasps are blocked (issue #15).
constexpr double kGap = 0.006;
constexpr double kGraspZ = 0.04, kPutawayZ = 0.06;
constexpr int kSlotsX = 5, kSlotsY = 8;
// Fixture slots with clearance (issue #15: placed pieces are obstacles): 10 mm between placed
// pieces along x; across, room for the fingers at the gripper's release width.
constexpr double kSlotX0 = 0.22, kSlotY0 = 0.19875, kSlotStepX = 0.06, kSlotStepY = 0.0575;

// Uniform in [0, 1) from the raw 64-bit engine output: portable, unlike std distributions.
double Uniform01(std::mt19937_64& rng) { return (rng() >> 11) * 0x1.0p-53; }
double Uniform(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * Uniform01(rng); }
uint64_t Below(std::mt19937_64& rng, uint64_t n) { return static_cast<uint64_t>(Uniform01(rng) * n); }

template <class T>
void Shuffle(std::vector<T>& v, std::mt19937_64& rng) {  // Fisher-Yates, portable
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[Below(rng, i)]);
}

// Axis-aligned extent of the footprint (box and released fingers, grown by kClear) at yaw.
void Extent(double yaw, double* w, double* h) {
  double c = std::abs(std::cos(yaw)), s = std::abs(std::sin(yaw));
  *w = std::max(kBoxW * c + kBoxH * s, 2 * (kFingerHalfX * c + kFingerOuterY * s)) + 2 * kClear;
  *h = std::max(kBoxW * s + kBoxH * c, 2 * (kFingerHalfX * s + kFingerOuterY * c)) + 2 * kClear;
}

// TCP pointing down (tool z = -cell z), rotated by yaw about the vertical.
Eigen::Matrix4d DownPose(double x, double y, double z, double yaw) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = posemath::RpyToMatrix(M_PI, 0, yaw);
  m.block<3, 1>(0, 3) = Eigen::Vector3d(x, y, z);
  return m;
}

void FormatNumber(std::string* out, double v) {
  char buf[40];
  if (std::abs(v) < 5e-16) v = 0;  // no "-0" or 1e-17 noise in files people read
  // The shortest form that reads back to the same double: "0.05", not "0.050000000000000003".
  for (const int digits : {15, 16, 17}) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  *out += buf;
}

// Footprints (centre, yaw) at least `gap` apart: a separating axis among the four edge normals.
bool Apart(double xa, double ya, double yawa, double xb, double yb, double yawb, double gap) {
  const double axes[4] = {yawa, yawa + M_PI / 2, yawb, yawb + M_PI / 2};
  for (double a : axes) {
    const double ux = std::cos(a), uy = std::sin(a);
    const auto radius = [&](double yaw) {
      return kBoxW / 2 * std::abs(ux * std::cos(yaw) + uy * std::sin(yaw)) +
             kBoxH / 2 * std::abs(-ux * std::sin(yaw) + uy * std::cos(yaw));
    };
    if (std::abs(ux * (xa - xb) + uy * (ya - yb)) > radius(yawa) + radius(yawb) + gap) return true;
  }
  return false;
}

// kRandom: each piece at a uniform place and yaw on the tray, redrawn while it overlaps one placed
// before. x, y, yaw per piece.
std::vector<std::array<double, 3>> RandomLayout(int n, std::mt19937_64& rng) {
  constexpr int kAttempts = 5000;
  std::vector<std::array<double, 3>> out;
  for (int i = 0; i < n; ++i) {
    bool placed = false;
    for (int a = 0; a < kAttempts && !placed; ++a) {
      const double yaw = Uniform(rng, -M_PI, M_PI);
      double w = 0, h = 0;
      Extent(yaw, &w, &h);
      const double x = Uniform(rng, kTrayCx - kTrayW / 2 + kTrayMargin + w / 2, kTrayCx + kTrayW / 2 - kTrayMargin - w / 2);
      const double y = Uniform(rng, kTrayCy - kTrayH / 2 + kTrayMargin + h / 2, kTrayCy + kTrayH / 2 - kTrayMargin - h / 2);
      placed = true;
      for (const auto& p : out) placed &= Apart(x, y, yaw, p[0], p[1], p[2], kGap);
      if (placed) out.push_back({x, y, yaw});
    }
    if (!placed)
      ThrowInvalidArgument("workpieces", "the random layout found no free place for piece " +
                                             std::to_string(i + 1) + " of " + std::to_string(n));
  }
  return out;
}

}  // namespace

cellplan::v1::Task GenerateDemoTask(const GenTaskOptions& options) {
  const int n = options.workpieces;
  if (n < 0 || n > kSlotsX * kSlotsY)
    ThrowInvalidArgument("workpieces", "the demo cell's fixture has 40 slots; asked for " +
                                           std::to_string(n) + " workpieces (0..40)");
  std::mt19937_64 rng(options.seed);
  cellplan::v1::Task task;
  const double home[6] = {M_PI / 2, -M_PI / 2, M_PI / 2, -M_PI / 2, -M_PI / 2, 0};
  for (double q : home) {
    task.mutable_start()->add_q(q);
    task.mutable_end()->add_q(q);
  }
  if (n == 0) return task;
  if (options.layout == TrayLayout::kRandom && n > kMaxRandomLayout)
    ThrowInvalidArgument("workpieces", "the random layout packs at most " + std::to_string(kMaxRandomLayout) +
                                           " pieces on the tray; asked for " + std::to_string(n) +
                                           " (the grid layout takes up to 40)");

  // The usable tray area is cut into a grid of cells, one workpiece per cell, so that no two
  // overlap however dense the tray is; the grid shape that leaves the most slack is chosen.
  const double uw = kTrayW - 2 * kTrayMargin, uh = kTrayH - 2 * kTrayMargin;
  int best_cols = 1;
  double best_slack = -1e9;
  double fw0 = 0, fh0 = 0;  // the footprint at yaw 0 (at yaw pi/2: swapped)
  Extent(0, &fw0, &fh0);
  for (int cols = 1; cols <= n; ++cols) {
    int rows = (n + cols - 1) / cols;
    double cw = uw / cols, ch = uh / rows;
    double slack = std::max(std::min(cw - fw0, ch - fh0), std::min(cw - fh0, ch - fw0));
    if (slack > best_slack + 1e-12) {
      best_slack = slack;
      best_cols = cols;
    }
  }
  const int cols = best_cols, rows = (n + cols - 1) / cols;
  const double cw = uw / cols, ch = uh / rows;
  std::vector<int> cells(cols * rows);
  std::iota(cells.begin(), cells.end(), 0);
  Shuffle(cells, rng);
  std::vector<int> slots(kSlotsX * kSlotsY);
  std::iota(slots.begin(), slots.end(), 0);
  Shuffle(slots, rng);
  // Drawn from its own stream: the grid layout's numbers stay as they were for a seed.
  std::mt19937_64 random_rng(options.seed ^ 0x5eed5eed5eed5eedull);
  const std::vector<std::array<double, 3>> random =
      options.layout == TrayLayout::kRandom ? RandomLayout(n, random_rng) : std::vector<std::array<double, 3>>{};

  for (int i = 0; i < n; ++i) {
    const int cell = cells[i];
    const double x0 = kTrayCx - uw / 2 + (cell % cols + 0.5) * cw;
    const double y0 = kTrayCy - uh / 2 + (cell / cols + 0.5) * ch;
    const double room_w = cw, room_h = ch;
    double yaw = 0, w = 0, h = 0;
    bool fits = false;
    for (int attempt = 0; attempt < 64 && !fits; ++attempt) {
      yaw = Uniform(rng, -M_PI, M_PI);
      Extent(yaw, &w, &h);
      fits = w <= room_w && h <= room_h;
    }
    if (!fits) {  // a tight cell: lie along whichever side fits, flipped at random
      yaw = (fw0 <= room_w && fh0 <= room_h) ? 0.0 : M_PI / 2;
      if (Uniform01(rng) < 0.5) yaw -= M_PI;
      Extent(yaw, &w, &h);
    }
    const double jx = std::max(0.0, (room_w - w) / 2), jy = std::max(0.0, (room_h - h) / 2);
    double x = x0 + Uniform(rng, -jx, jx), y = y0 + Uniform(rng, -jy, jy);
    if (options.layout == TrayLayout::kRandom) x = random[i][0], y = random[i][1], yaw = random[i][2];
    const int slot = slots[i];
    const double sx = kSlotX0 + (slot % kSlotsX) * kSlotStepX;
    const double sy = kSlotY0 + (slot / kSlotsX) * kSlotStepY;

    auto* wp = task.add_workpieces();
    wp->set_id("wp" + std::to_string(i));
    wp->set_symmetry(2);
    posemath::ToProto(DownPose(x, y, kGraspZ, yaw), wp->add_grasp_poses());
    posemath::ToProto(DownPose(sx, sy, kPutawayZ, 0), wp->add_putaway_poses());
  }
  // Approach and retreat at the defaults, written out so that the task shows them.
  task.mutable_linear()->set_approach(0.05);
  task.mutable_linear()->set_retreat(0.05);
  for (double c : {0.0, 0.0, 1.0}) task.mutable_linear()->add_retreat_direction(c);
  return task;
}

std::string TaskToYaml(const cellplan::v1::Task& task) {
  std::string out = "# cellplan task (poses: TCP in the cell frame, 4x4 row-major)\n";
  auto list = [&](const auto& values) {
    out += "[";
    for (int i = 0; i < values.size(); ++i) {
      if (i) out += ", ";
      FormatNumber(&out, values[i]);
    }
    out += "]";
  };
  out += "start: ";
  list(task.start().q());
  out += "\nend: ";
  list(task.end().q());
  out += "\n";
  if (task.grasp_dwell_s() != 0 || task.putaway_dwell_s() != 0) {
    out += "dwell: {grasp: ";
    FormatNumber(&out, task.grasp_dwell_s());
    out += ", putaway: ";
    FormatNumber(&out, task.putaway_dwell_s());
    out += "}\n";
  }
  const auto& lin = task.linear();
  if (lin.has_approach()) {
    out += "approach: ";  // m back along the tool z
    FormatNumber(&out, lin.approach());
    out += "\n";
  }
  if (lin.has_retreat()) {
    out += "retreat: ";
    FormatNumber(&out, lin.retreat());
    out += "\n";
  }
  if (lin.retreat_direction_size() == 3) {
    out += "retreat_direction: ";
    list(lin.retreat_direction());
    out += "\n";
  }
  out += task.workpieces().empty() ? "workpieces: []\n" : "workpieces:\n";
  for (const auto& w : task.workpieces()) {
    out += "  - id: " + w.id() + "\n";
    if (!w.type().empty()) out += "    type: " + w.type() + "\n";
    out += "    symmetry: " + std::to_string(std::max<uint32_t>(1, w.symmetry())) + "\n";
    for (int k = 0; k < 2; ++k) {
      const auto& poses = k == 0 ? w.grasp_poses() : w.putaway_poses();
      out += k == 0 ? "    grasp_poses:\n" : "    putaway_poses:\n";
      for (const auto& p : poses) {
        out += "      - ";
        list(p.m());
        out += "\n";
      }
    }
  }
  if (!task.precedence().empty()) {
    out += "precedence:\n";
    for (const auto& p : task.precedence()) out += "  - [" + p.before() + ", " + p.after() + "]\n";
  }
  return out;
}

std::string TaskToText(const cellplan::v1::Task& task) {
  std::string out;
  auto line = [&](const auto& values) {
    for (int i = 0; i < values.size(); ++i) {
      if (i) out += "\t";
      FormatNumber(&out, values[i]);
    }
    out += "\n";
  };
  line(task.start().q());
  line(task.end().q());
  for (const auto& w : task.workpieces()) {
    line(w.grasp_poses(0).m());
    line(w.putaway_poses(0).m());
  }
  return out;
}

}  // namespace cellplan::client
