#pragma once
// The broad phase over the workpieces present during one move (issue #15): their bounding boxes
// in the cell frame in a small AABB tree, built once per query (CollisionModel::IndexPieces), so
// that a body far from every piece costs one box test instead of one per piece. The pieces lie in
// clusters (tray, fixture) low in the cell: most arm bodies miss the root box already.
//
// Exact as a filter: a box overlaps a node's box whenever it overlaps a piece's box below it
// (same margin test), so the pieces Query returns are exactly those whose own box test passes.
// SpheresNear refines a hit for a body given by covering spheres (a URDF link): a sphere farther
// than the margin from a piece's box is farther from the piece inside it, so a piece no sphere
// comes near is one the narrow phase's sphere test would find apart too (conservative filter).
#include <Eigen/Core>
#include <vector>

namespace cellplan::collision {

struct AxisBox {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
};

// Closer than `margin` along every axis (the boxes' margin test of CollisionModel::Check).
inline bool BoxesOverlap(const AxisBox& a, const AxisBox& b, double margin) {
  return (a.lo.array() <= b.hi.array() + margin).all() &&
         (b.lo.array() <= a.hi.array() + margin).all();
}

class PieceIndex {
 public:
  PieceIndex() = default;
  // boxes[i]: piece i's bounding box in the cell frame.
  explicit PieceIndex(std::vector<AxisBox> boxes);

  // Appends the indices of the pieces whose box overlaps `box` (BoxesOverlap, `margin`) to *out,
  // in no particular order.
  void Query(const AxisBox& box, double margin, std::vector<int>* out) const;
  // Whether some sphere (centres as columns, cell frame; radii, where a radius of -1e30 pads and
  // never touches) is within `margin` of piece i's box: distance from its centre to the box at most
  // radius + margin (+ 1 nm for rounding). False: the spheres are all apart from the piece.
  bool SpheresNear(int i, const Eigen::Ref<const Eigen::Matrix3Xd>& centres,
                   const Eigen::Ref<const Eigen::ArrayXd>& radii, double margin) const;
  size_t size() const { return boxes_.size(); }
  const AxisBox& box(int i) const { return boxes_[i]; }

 private:
  struct Node {
    AxisBox box;           // of every piece below
    int left = -1, right = -1;  // children; -1: a leaf over order_[begin, end)
    int begin = 0, end = 0;
  };
  int Build(int begin, int end);

  std::vector<AxisBox> boxes_;
  std::vector<int> order_;  // piece indices, grouped by leaf
  std::vector<Node> nodes_;  // nodes_[0] is the root
};

}  // namespace cellplan::collision
