#pragma once
// How an e2e re-check reads one plan.json segment: the kind it is checked as and its rest-pose
// ends, so that contact with a support is allowed exactly where the planner allows it (the
// contact zone of a grasp_retreat's start or a put_approach's end). Shared by the world re-check
// (issue #15) and the exact-mesh re-check (issue #12).
#include <nlohmann/json.hpp>

#include <string>

#include "cellplan/v1/path.pb.h"
#include "common/kinematics/joints.h"

namespace cellplan::e2e {

struct SegmentCheckAs {
  v1::SegmentKind kind = v1::SEGMENT_KIND_TRANSFER;  // as written in the plan
  v1::SegmentKind check_kind = v1::SEGMENT_KIND_TRANSFER;  // as the planner checked it
  bool put_back = false;  // a put-back's way down is its grasp retreat reversed
  kinematics::Joints a, b;  // the ends in the order the planner's world takes them
};

// False with `problem` set when the kind is unknown or the segment has fewer than 2 points.
bool ReadSegmentCheckAs(const nlohmann::json& segment, SegmentCheckAs* out, std::string* problem);

// The segment's points as joints.
kinematics::Joints PointQ(const nlohmann::json& point);

}  // namespace cellplan::e2e
