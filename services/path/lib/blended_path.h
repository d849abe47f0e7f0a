#pragma once
// The geometric path the arm executes through a joint-space polyline: straight segments joined by
// circular blends (Kunz & Stilman, "Time-Optimal Trajectory Generation for Path Following with
// Bounded Acceleration and Velocity", RSS 2012). Each interior waypoint i gets a blend circle
// tangent to its two segments whose distance from the waypoint is at most deviation[i] (rad,
// Euclidean in joint space), and that uses at most half of a segment it shares with another
// blend (the whole of the first and the last segment), so neighbouring blends never overlap. A waypoint with deviation 0 (or a reversal) is a sharp corner: the arm must stop
// there. The path is C1 (continuous tangent) except at sharp corners; it is parameterised by its
// arc length s.
//
// Thread model: immutable after construction; Eval may be called from any thread.
#include <vector>

#include "services/path/lib/planning_space.h"

namespace cellplan::path {

struct PathPiece {
  double s0 = 0, length = 0;
  bool arc = false;
  // Line: q = p0 + dir * (s - s0), |dir| = 1.
  Joints p0 = Joints::Zero(), dir = Joints::Zero();
  // Arc: q = center + r (cos(phi) x + sin(phi) y), phi = (s - s0) / r, |x| = |y| = 1, x . y = 0.
  Joints center = Joints::Zero(), x = Joints::Zero(), y = Joints::Zero();
  double radius = 0;
  // q(s), dq/ds and d2q/ds2 at s (clamped to the piece).
  void Eval(double s, Joints* q, Joints* dq, Joints* ddq) const;
};

class BlendedPath {
 public:
  // `waypoints` without consecutive duplicates, at least 2; `deviation` one per waypoint (the
  // end values are ignored).
  BlendedPath(const std::vector<Joints>& waypoints, const std::vector<double>& deviation);

  double Length() const { return length_; }
  const std::vector<PathPiece>& Pieces() const { return pieces_; }
  // Arc-length positions where the arm must be at rest besides the ends (sharp corners).
  const std::vector<double>& Stops() const { return stops_; }
  // For each interior waypoint: the index of its blend arc in Pieces(), or -1 (sharp corner or
  // collinear, no arc).
  int ArcOfWaypoint(size_t i) const { return arc_of_waypoint_[i]; }
  // Index of the piece holding s (the later one at a junction).
  size_t PieceAt(double s) const;
  void Eval(double s, Joints* q, Joints* dq = nullptr, Joints* ddq = nullptr) const;

 private:
  std::vector<PathPiece> pieces_;
  std::vector<double> stops_;
  std::vector<int> arc_of_waypoint_;
  double length_ = 0;
};

}  // namespace cellplan::path
