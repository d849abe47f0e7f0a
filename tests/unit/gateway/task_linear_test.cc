// Approach, retreat and the linear TCP speed in task files and in the gateway's input check
// (issue #15): defaults, per-workpiece overrides, 0 turns a move off, errors name the field.
#include <gtest/gtest.h>

#include <string>

#include "common/status/status.h"
#include "gateway/client/task_file.h"
#include "gateway/plan/linear_moves.h"

namespace cellplan {
namespace {

const char* kHead = R"(start: [0, -1.57, 1.57, -1.57, -1.57, 0]
end: [0.1, -1.57, 1.57, -1.57, -1.57, 0]
)";
const char* kWorkpieces = R"(workpieces:
  - id: a
    grasp_poses: [[1, 0, 0, 0.4, 0, -1, 0, -0.3, 0, 0, -1, 0.04, 0, 0, 0, 1]]
    putaway_poses: [[1, 0, 0, 0.3, 0, -1, 0, 0.2, 0, 0, -1, 0.06, 0, 0, 0, 1]]
  - id: b
    approach: 0
    retreat: 0.08
    retreat_direction: [0, 0, 2]
    grasp_poses: [[1, 0, 0, 0.4, 0, -1, 0, -0.3, 0, 0, -1, 0.04, 0, 0, 0, 1]]
    putaway_poses: [[1, 0, 0, 0.3, 0, -1, 0, 0.2, 0, 0, -1, 0.06, 0, 0, 0, 1]]
)";

client::TaskContext Context() {
  client::TaskContext c;
  c.default_type = "box";
  return c;
}

v1::Task Parse(const std::string& extra) {
  return client::ParseTaskYaml(std::string(kHead) + extra + kWorkpieces, "task.yaml", Context());
}

std::string FieldOf(const std::string& extra) {
  try {
    Parse(extra);
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    return e.status().field;
  }
  ADD_FAILURE() << "no error for " << extra;
  return "";
}

TEST(TaskLinear, DefaultsOverridesAndOff) {
  const v1::Task plain = Parse("");
  EXPECT_FALSE(plain.linear().has_approach());
  std::vector<v1::LinearMoves> moves;
  double speed = 0;
  ASSERT_TRUE(gateway::plan::ResolveLinearMoves(plain, &moves, &speed).ok());
  ASSERT_EQ(moves.size(), 2u);
  EXPECT_DOUBLE_EQ(speed, 0.25);
  EXPECT_DOUBLE_EQ(moves[0].approach(), 0.05);  // the defaults
  EXPECT_DOUBLE_EQ(moves[0].retreat(), 0.05);
  ASSERT_EQ(moves[0].retreat_direction_size(), 3);
  EXPECT_DOUBLE_EQ(moves[0].retreat_direction(2), 1.0);  // up in the cell frame
  EXPECT_DOUBLE_EQ(moves[1].approach(), 0.0);  // turned off by the workpiece
  EXPECT_DOUBLE_EQ(moves[1].retreat(), 0.08);
  EXPECT_DOUBLE_EQ(moves[1].retreat_direction(2), 1.0);  // normalised

  const v1::Task set = Parse("approach: 0.03\nretreat: 0\nretreat_direction: [1, 0, 0]\nlinear_speed: 0.1\n");
  ASSERT_TRUE(gateway::plan::ResolveLinearMoves(set, &moves, &speed).ok());
  EXPECT_DOUBLE_EQ(speed, 0.1);
  EXPECT_DOUBLE_EQ(moves[0].approach(), 0.03);
  EXPECT_DOUBLE_EQ(moves[0].retreat(), 0.0);
  EXPECT_DOUBLE_EQ(moves[0].retreat_direction(0), 1.0);
  EXPECT_DOUBLE_EQ(moves[1].approach(), 0.0);
  EXPECT_DOUBLE_EQ(moves[1].retreat(), 0.08);
  EXPECT_DOUBLE_EQ(moves[1].retreat_direction(2), 1.0);  // the workpiece's own direction
}

TEST(TaskLinear, TaskFileErrorsNameTheField) {
  EXPECT_EQ(FieldOf("approach: -0.01\n"), "approach");
  EXPECT_EQ(FieldOf("retreat: 2\n"), "retreat");
  EXPECT_EQ(FieldOf("retreat: far\n"), "retreat");
  EXPECT_EQ(FieldOf("retreat_direction: [0, 0]\n"), "retreat_direction");
  EXPECT_EQ(FieldOf("retreat_direction: [0, 0, 0]\n"), "retreat_direction");
  EXPECT_EQ(FieldOf("linear_speed: 0\n"), "linear_speed");
  EXPECT_EQ(FieldOf("linear_speed: 3\n"), "linear_speed");
  try {
    client::ParseTaskYaml(std::string(kHead) + R"(workpieces:
  - id: a
    approach: .nan
    grasp_poses: [[1, 0, 0, 0.4, 0, -1, 0, -0.3, 0, 0, -1, 0.04, 0, 0, 0, 1]]
    putaway_poses: [[1, 0, 0, 0.3, 0, -1, 0, 0.2, 0, 0, -1, 0.06, 0, 0, 0, 1]]
)", "task.yaml", Context());
    ADD_FAILURE() << "NaN approach accepted";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "workpieces[0].approach");
  }
}

TEST(TaskLinear, GatewayInputErrorsNameTheField) {
  v1::Task task = Parse("");
  std::vector<v1::LinearMoves> moves;
  double speed = 0;
  const auto field = [&](const v1::Task& t) {
    const Status s = gateway::plan::ResolveLinearMoves(t, &moves, &speed);
    EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
    return s.field;
  };
  v1::Task t = task;
  t.mutable_linear()->set_approach(-1);
  EXPECT_EQ(field(t), "task.linear.approach");
  t = task;
  t.mutable_workpieces(1)->mutable_linear()->add_retreat_direction(1);  // now 4 numbers
  EXPECT_EQ(field(t), "task.workpieces[1].linear.retreat_direction");
  t = task;
  t.set_linear_speed(-0.1);
  EXPECT_EQ(field(t), "task.linear_speed");
  t = task;
  t.mutable_workpieces(0)->mutable_linear()->set_retreat(1.5);
  EXPECT_EQ(field(t), "task.workpieces[0].linear.retreat");
}

}  // namespace
}  // namespace cellplan
