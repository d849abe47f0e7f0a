#pragma once
// The cell file (YAML) a user writes: the robot, the obstacles, the gripper and the workpiece types.
// See deploy/demo/cell.yaml for the format.
#include <string>

#include "cellplan/v1/types.pb.h"

namespace cellplan::config {

struct CellFile {
  cellplan::v1::RobotModel robot;
  cellplan::v1::CellModel cell;
};

// Throws StatusError(INVALID_ARGUMENT) naming the file and the YAML key path (and line) at fault.
// Mesh paths are resolved relative to the file's folder and their bytes embedded in the message.
CellFile LoadCellFile(const std::string& path);
CellFile ParseCellYaml(const std::string& yaml_text, const std::string& base_dir,
                       const std::string& source_name);

// A stable hash of the robot and cell content (16 hex digits), for caches keyed by cell and as the
// scene hash of the wire (see common/config/scene.h). The cell's `name` is left out: it changes no
// geometry. Everything else counts, obstacle names included (they appear in collision reports and
// allowed_collisions).
std::string CellContentHash(const cellplan::v1::RobotModel& robot,
                            const cellplan::v1::CellModel& cell);

}  // namespace cellplan::config
