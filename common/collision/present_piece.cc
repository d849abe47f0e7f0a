#include "common/collision/present_piece.h"

#include "common/kinematics/robot_proto.h"
#include "common/status/status.h"

namespace cellplan::collision {

std::vector<PresentPiece> PresentPiecesFromProto(
    const google::protobuf::RepeatedPtrField<cellplan::v1::PresentWorkpiece>& msg,
    const CellModel& cell, const std::string& field) {
  if (msg.size() > kMaxPresentPieces) {
    ThrowInvalidArgument(field, std::to_string(msg.size()) + " present workpieces; at most " +
                                    std::to_string(kMaxPresentPieces));
  }
  std::vector<PresentPiece> out;
  out.reserve(msg.size());
  for (int i = 0; i < msg.size(); ++i) {
    const cellplan::v1::PresentWorkpiece& w = msg[i];
    const std::string f = field + "[" + std::to_string(i) + "]";
    if (w.id().empty()) ThrowInvalidArgument(f + ".id", "a present workpiece needs an id");
    PresentPiece p;
    p.id = w.id();
    p.type = -1;
    for (size_t k = 0; k < cell.workpiece_types.size(); ++k) {
      if (cell.workpiece_types[k].name == w.type()) p.type = static_cast<int>(k);
    }
    if (p.type < 0) {
      ThrowInvalidArgument(f + ".type", "unknown workpiece type '" + w.type() +
                                            "' (not in cell.workpiece_types)");
    }
    p.pose = kinematics::PoseFromProto(w.pose(), f + ".pose");
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace cellplan::collision
