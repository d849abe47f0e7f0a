#include "services/path/lib/query_world.h"

#include <algorithm>
#include <cmath>

#include "common/kinematics/forward_kinematics.h"
#include "common/status/status.h"

namespace cellplan::path {
namespace {

double ShapeRadius(const collision::Shape& s) {
  switch (s.kind) {
    case collision::Shape::Kind::kBox: return s.box_size.norm() / 2;
    case collision::Shape::Kind::kCylinder: return std::hypot(s.radius, s.length / 2);
    case collision::Shape::Kind::kSphere: return s.radius;
    case collision::Shape::Kind::kCapsule: return s.radius + s.length / 2;
    case collision::Shape::Kind::kMesh: {
      double r = 0;
      for (const auto& v : s.mesh.vertices) r = std::max(r, v.norm());
      return r;
    }
  }
  return 0;
}

StateCheck ToState(const collision::CollisionResult& r) {
  return r.in_collision ? StateCheck{false, r.body_a, r.body_b} : StateCheck{};
}

}  // namespace

QueryWorld::QueryWorld(const collision::CollisionModel& model, const v1::SegmentSpec& spec,
                       const Joints& start, const Joints& goal, const std::string& field)
    : model_(model), holding_(spec.holding()) {
  const collision::CellModel& cell = model.cell();
  if (!v1::SegmentKind_IsValid(spec.kind())) {
    ThrowInvalidArgument(field + ".kind", "unknown segment kind " + std::to_string(spec.kind()));
  }
  pieces_ = collision::PresentPiecesFromProto(spec.present(), cell, field + ".present");
  index_ = model.IndexPieces(pieces_);
  for (size_t k = 0; k < cell.workpiece_types.size(); ++k) {
    if (cell.workpiece_types[k].name == holding_) {
      held_type_ = static_cast<int>(k);
      held_radius_ = ShapeRadius(cell.workpiece_types[k].shape);
    }
  }
  if (held_type_ < 0 || cell.phased_collisions.empty()) return;  // zones matter for a held piece
  const auto zone = [&](int phase, const Joints& q, double radius) {
    bool any = false;
    for (const auto& p : cell.phased_collisions) any = any || (p.kinds & (1u << phase));
    if (any) zones_.push_back({phase, HeldPose(q), radius});
  };
  switch (spec.kind()) {
    case v1::SEGMENT_KIND_GRASP_RETREAT:
    case v1::SEGMENT_KIND_PUT_RETREAT:
      zone(spec.kind(), start, cell.contact_zone);  // leaves the support it rested on
      break;
    case v1::SEGMENT_KIND_GRASP_APPROACH:
    case v1::SEGMENT_KIND_PUT_APPROACH:
      zone(spec.kind(), goal, cell.contact_zone);  // lands on its support
      break;
    default: {
      // A transfer's end is a rest pose only if the held piece rests on a support there that
      // the kinds' pairs allow, and the unconditional pairs do not (see the header).
      const auto rests = [&](const Joints& q, uint32_t phases) {
        collision::CheckOptions o;
        o.holding = holding_;
        if (!model_.Check(q, o).in_collision) return false;
        o.allow_phases = phases;
        return !model_.Check(q, o).in_collision;
      };
      const double r = std::max(cell.contact_zone, kTransferRestZone);
      for (const int k : {v1::SEGMENT_KIND_GRASP_RETREAT, v1::SEGMENT_KIND_PUT_RETREAT})
        if (rests(start, collision::PhaseBit(k))) zone(k, start, r);
      for (const int k : {v1::SEGMENT_KIND_GRASP_APPROACH, v1::SEGMENT_KIND_PUT_APPROACH})
        if (rests(goal, collision::PhaseBit(k))) zone(k, goal, r);
      break;
    }
  }
}

Eigen::Isometry3d QueryWorld::HeldPose(const Joints& q) const {
  return kinematics::ForwardKinematics(model_.robot(), q) *
         model_.cell().workpiece_types[held_type_].grasp_offset;
}

uint32_t QueryWorld::PhasesAt(const Joints& q) const {
  if (zones_.empty()) return 0;
  const Eigen::Isometry3d pose = HeldPose(q);
  uint32_t phases = 0;
  for (const Zone& z : zones_) {
    // Every point of the held piece moves at most |dt| + angle * radius from its rest position.
    const double dt = (pose.translation() - z.rest.translation()).norm();
    const double angle = Eigen::AngleAxisd(z.rest.linear().transpose() * pose.linear()).angle();
    if (dt + std::abs(angle) * held_radius_ <= z.radius) phases |= collision::PhaseBit(z.phase);
  }
  return phases;
}

StateCheck QueryWorld::Check(const Joints& q) const {
  collision::CheckOptions o;
  o.holding = holding_;
  o.released = holding_.empty();
  o.allow_phases = PhasesAt(q);
  o.pieces = &pieces_;
  o.piece_index = &index_;
  return ToState(model_.Check(q, o));
}

StateCheck QueryWorld::PiecesOnly(const Joints& q) const {
  collision::CheckOptions o;
  o.holding = holding_;
  o.released = holding_.empty();
  o.pieces = &pieces_;
  o.piece_index = &index_;
  o.skip_cell = true;
  return ToState(model_.Check(q, o));
}

PlanningSpace QueryWorld::Space(const PlanningSpace& base) const {
  PlanningSpace s = base;
  s.check = [this](const Joints& q) { return Check(q); };
  return s;
}

PlanningSpace RestPoseAdviceSpace(const collision::CollisionModel& model, const PlanningSpace& base,
                                  const std::string& holding) {
  if (holding.empty()) return base;
  PlanningSpace s = base;
  s.check = [&model, holding](const Joints& q) {
    collision::CheckOptions o;
    o.holding = holding;
    o.allow_phases = collision::PhaseBit(v1::SEGMENT_KIND_GRASP_RETREAT) |
                     collision::PhaseBit(v1::SEGMENT_KIND_PUT_APPROACH);
    return ToState(model.Check(q, o));
  };
  return s;
}

PlanningSpace QueryWorld::PiecesSpace(const PlanningSpace& base) const {
  PlanningSpace s = base;
  s.check = [this](const Joints& q) { return PiecesOnly(q); };
  return s;
}

}  // namespace cellplan::path
