#include "common/collision/piece_index.h"

#include <algorithm>
#include <numeric>

namespace cellplan::collision {
namespace {

constexpr int kLeafSize = 4;  // pieces per leaf: a few box tests beat a deeper descent

}  // namespace

PieceIndex::PieceIndex(std::vector<AxisBox> boxes) : boxes_(std::move(boxes)) {
  if (boxes_.empty()) return;
  order_.resize(boxes_.size());
  std::iota(order_.begin(), order_.end(), 0);
  nodes_.reserve(2 * boxes_.size() / kLeafSize + 2);
  Build(0, static_cast<int>(order_.size()));
}

int PieceIndex::Build(int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  AxisBox box = boxes_[order_[begin]];
  for (int k = begin + 1; k < end; ++k) {
    box.lo = box.lo.cwiseMin(boxes_[order_[k]].lo);
    box.hi = box.hi.cwiseMax(boxes_[order_[k]].hi);
  }
  nodes_[id].box = box;
  nodes_[id].begin = begin;
  nodes_[id].end = end;
  if (end - begin <= kLeafSize) return id;
  // Median split of the centres along the box's longest axis.
  int axis = 0;
  (box.hi - box.lo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  const auto centre = [&](int i) { return boxes_[i].lo[axis] + boxes_[i].hi[axis]; };
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) { return centre(a) < centre(b); });
  const int left = Build(begin, mid);
  const int right = Build(mid, end);
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

bool PieceIndex::SpheresNear(int i, const Eigen::Ref<const Eigen::Matrix3Xd>& centres,
                             const Eigen::Ref<const Eigen::ArrayXd>& radii, double margin) const {
  constexpr double kSlack = 1e-9;  // m: rounding of the box (WorldAabb) and of the distance
  const AxisBox& b = boxes_[i];
  for (Eigen::Index k = 0; k < centres.cols(); ++k) {
    const double reach = radii[k] + margin + kSlack;
    if (reach < 0) continue;  // padding
    const Eigen::Vector3d c = centres.col(k);
    const Eigen::Vector3d out = (b.lo - c).cwiseMax(c - b.hi).cwiseMax(0.0);  // per axis, outside
    if (out.squaredNorm() <= reach * reach) return true;
  }
  return false;
}

void PieceIndex::Query(const AxisBox& box, double margin, std::vector<int>* out) const {
  if (nodes_.empty()) return;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (!BoxesOverlap(box, n.box, margin)) continue;
    if (n.left < 0) {
      for (int k = n.begin; k < n.end; ++k) {
        if (BoxesOverlap(box, boxes_[order_[k]], margin)) out->push_back(order_[k]);
      }
      continue;
    }
    stack[top++] = n.left;
    stack[top++] = n.right;
  }
}

}  // namespace cellplan::collision
