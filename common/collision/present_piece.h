#pragma once
// A workpiece lying in the cell during one move (v1::PresentWorkpiece): an obstacle besides the
// cell's own bodies, checked per query (the static cell's roadmaps stay shared). Its shape is its
// workpiece type's; collision answers name it "workpiece:<id>".
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "cellplan/v1/types.pb.h"
#include "common/collision/cell_model.h"

namespace cellplan::collision {

struct PresentPiece {
  std::string id;
  int type = 0;  // index into CellModel.workpiece_types
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // workpiece frame in the cell frame
};

// At most this many present workpieces per move (the sequencer's workpiece cap).
inline constexpr int kMaxPresentPieces = 1000;

// Validates and converts `msg` (`field` names the list, e.g. "segment.present"): at most
// kMaxPresentPieces, each with a non-empty id, a type of `cell` and a rigid pose (the one pose
// check, kinematics::PoseFromProto). StatusError(INVALID_ARGUMENT) names the element's field, e.g.
// "segment.present[3].type".
std::vector<PresentPiece> PresentPiecesFromProto(
    const google::protobuf::RepeatedPtrField<cellplan::v1::PresentWorkpiece>& msg,
    const CellModel& cell, const std::string& field);

}  // namespace cellplan::collision
