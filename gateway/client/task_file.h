#pragma once
// The task a cell controller hands to `cellplan plan`: YAML or the thesis's plain-text format, read
// into a v1::Task. Every error is a StatusError(INVALID_ARGUMENT) whose message starts with
// "<file>, line <n>: " and whose field names the offending entry (e.g. "workpieces[2].grasp_poses[0]").
#include <string>

#include "cellplan/v1/gateway.pb.h"
#include "cellplan/v1/types.pb.h"

namespace cellplan::client {

enum class TaskFormat { kAuto, kYaml, kText };

// Where the poses of the task file live. YAML poses are in the cell frame unless the file says
// `frame: base`; the thesis's text format is always in the robot base frame. Poses given in the
// base frame are mapped into the cell frame with the robot's base_pose (IK works in the cell frame).
struct TaskContext {
  cellplan::v1::RobotModel robot;  // for base_pose
  std::string default_type;        // the cell's first workpiece type (text format)
};

// Reads and parses a task file. The format is chosen from the content when kAuto (a line of only
// numbers first = text; otherwise YAML), the extension .txt/.tsv forcing text and .yaml/.yml YAML.
cellplan::v1::Task LoadTaskFile(const std::string& path, const TaskContext& context,
                                TaskFormat format = TaskFormat::kAuto);

cellplan::v1::Task ParseTaskYaml(const std::string& text, const std::string& source_name,
                                 const TaskContext& context);
cellplan::v1::Task ParseTaskText(const std::string& text, const std::string& source_name,
                                 const TaskContext& context);

// True when `text` looks like the thesis's plain-text format (first non-blank line all numbers).
bool LooksLikeTextTask(const std::string& text);

}  // namespace cellplan::client
