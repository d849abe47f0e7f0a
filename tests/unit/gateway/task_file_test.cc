#include "gateway/client/task_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "common/status/status.h"

namespace cellplan::client {
namespace {

TaskContext Context(double base_x = 0) {
  TaskContext c;
  c.default_type = "box";
  if (base_x != 0) {
    double m[16] = {1, 0, 0, base_x, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    for (double v : m) c.robot.mutable_base_pose()->add_m(v);
  }
  return c;
}

// Runs fn, expects INVALID_ARGUMENT, returns "message | field".
template <class F>
std::string ErrorOf(F fn) {
  try {
    fn();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    return e.status().message + " | " + e.status().field;
  }
  ADD_FAILURE() << "no error";
  return "";
}

const char* kYaml = R"(start: [0, -1.57, 1.57, -1.57, -1.57, 0]
end: [0.1, -1.57, 1.57, -1.57, -1.57, 0]
dwell: {grasp: 0.2, putaway: 0.3}
workpieces:
  - id: a
    type: box
    symmetry: 2
    grasp_poses:
      - [1, 0, 0, 0.4, 0, -1, 0, -0.3, 0, 0, -1, 0.04, 0, 0, 0, 1]
    putaway_poses:
      - [[1, 0, 0, 0.3], [0, -1, 0, 0.2], [0, 0, -1, 0.06], [0, 0, 0, 1]]
  - id: b
    grasp_poses:
      - {xyz: [0.45, -0.25, 0.04], rpy: [3.141592653589793, 0, 0.5]}
      - {xyz: [0.45, -0.25, 0.04], rpy: [3.141592653589793, 0, 1.0]}
    putaway_poses: [1, 0, 0, 0.35, 0, -1, 0, 0.2, 0, 0, -1, 0.06, 0, 0, 0, 1]
precedence:
  - [a, b]
  - {before: b, after: a}
)";

TEST(TaskYaml, ParsesEveryPoseFormAndPrecedenceForm) {
  auto t = ParseTaskYaml(kYaml, "task.yaml", Context());
  ASSERT_EQ(t.start().q_size(), 6);
  EXPECT_DOUBLE_EQ(t.end().q(0), 0.1);
  EXPECT_DOUBLE_EQ(t.grasp_dwell_s(), 0.2);
  EXPECT_DOUBLE_EQ(t.putaway_dwell_s(), 0.3);
  ASSERT_EQ(t.workpieces_size(), 2);
  const auto& a = t.workpieces(0);
  EXPECT_EQ(a.id(), "a");
  EXPECT_EQ(a.type(), "box");
  EXPECT_EQ(a.symmetry(), 2u);
  ASSERT_EQ(a.grasp_poses(0).m_size(), 16);
  EXPECT_DOUBLE_EQ(a.grasp_poses(0).m(3), 0.4);
  EXPECT_DOUBLE_EQ(a.putaway_poses(0).m(7), 0.2);
  EXPECT_DOUBLE_EQ(a.putaway_poses(0).m(10), -1);
  const auto& b = t.workpieces(1);
  EXPECT_EQ(b.type(), "");
  EXPECT_EQ(b.symmetry(), 1u);
  ASSERT_EQ(b.grasp_poses_size(), 2);
  // rpy (pi, 0, 0.5): x axis = (cos 0.5, sin 0.5, 0), z axis down.
  EXPECT_NEAR(b.grasp_poses(0).m(0), std::cos(0.5), 1e-12);
  EXPECT_NEAR(b.grasp_poses(0).m(4), std::sin(0.5), 1e-12);
  EXPECT_NEAR(b.grasp_poses(0).m(10), -1, 1e-12);
  EXPECT_NEAR(b.grasp_poses(0).m(3), 0.45, 1e-12);
  ASSERT_EQ(b.putaway_poses_size(), 1);  // a single pose written directly
  ASSERT_EQ(t.precedence_size(), 2);
  EXPECT_EQ(t.precedence(0).before(), "a");
  EXPECT_EQ(t.precedence(1).before(), "b");
}

TEST(TaskYaml, UnknownKeyNamesLineAndField) {
  std::string text = kYaml;
  text.replace(text.find("    symmetry: 2"), 15, "    symetry: 2");
  std::string err = ErrorOf([&] { ParseTaskYaml(text, "task.yaml", Context()); });
  EXPECT_NE(err.find("task.yaml, line 7:"), std::string::npos) << err;
  EXPECT_NE(err.find("unknown key 'symetry'"), std::string::npos) << err;
  EXPECT_NE(err.find("| workpieces[0].symetry"), std::string::npos) << err;
}

TEST(TaskYaml, BadNumberNonRigidPoseAndMissingKeys) {
  std::string text = kYaml;
  text.replace(text.find("0.4, 0, -1"), 3, "abc");
  std::string err = ErrorOf([&] { ParseTaskYaml(text, "t.yaml", Context()); });
  EXPECT_NE(err.find("t.yaml, line 9:"), std::string::npos) << err;
  EXPECT_NE(err.find("workpieces[0].grasp_poses[0][3]"), std::string::npos) << err;

  text = kYaml;
  text.replace(text.find("[1, 0, 0, 0.4"), 13, "[2, 0, 0, 0.4");
  err = ErrorOf([&] { ParseTaskYaml(text, "t.yaml", Context()); });
  EXPECT_NE(err.find("not orthonormal"), std::string::npos) << err;
  EXPECT_NE(err.find("| workpieces[0].grasp_poses[0]"), std::string::npos) << err;

  err = ErrorOf([&] { ParseTaskYaml("start: [0,0,0,0,0,0]\nend: [0,0,0,0,0,0]\n", "t.yaml", Context()); });
  EXPECT_NE(err.find("missing key 'workpieces'"), std::string::npos) << err;

  err = ErrorOf([&] { ParseTaskYaml("start: [0,0,0]\nend: [0,0,0,0,0,0]\nworkpieces: []\n", "t.yaml", Context()); });
  EXPECT_NE(err.find("t.yaml, line 1:"), std::string::npos) << err;
  EXPECT_NE(err.find("expected 6 numbers, got 3"), std::string::npos) << err;

  err = ErrorOf([&] { ParseTaskYaml("start: [0,0,0,0,0,0\n", "t.yaml", Context()); });
  EXPECT_NE(err.find("YAML syntax error"), std::string::npos) << err;
}

TEST(TaskYaml, PrecedenceMustNameKnownWorkpieces) {
  std::string text = kYaml;
  text.replace(text.find("[a, b]"), 6, "[a, zz]");
  std::string err = ErrorOf([&] { ParseTaskYaml(text, "t.yaml", Context()); });
  EXPECT_NE(err.find("t.yaml, line 18:"), std::string::npos) << err;
  EXPECT_NE(err.find("unknown workpiece id 'zz'"), std::string::npos) << err;
  EXPECT_NE(err.find("| precedence[0]"), std::string::npos) << err;
}

TEST(TaskYaml, DuplicateIdIsAnError) {
  std::string text = kYaml;
  text.replace(text.find("id: b"), 5, "id: a");
  std::string err = ErrorOf([&] { ParseTaskYaml(text, "t.yaml", Context()); });
  EXPECT_NE(err.find("duplicate workpiece id 'a'"), std::string::npos) << err;
}

TEST(TaskYaml, BaseFrameIsMappedIntoTheCell) {
  std::string text = "frame: base\n" + std::string(kYaml);
  auto t = ParseTaskYaml(text, "t.yaml", Context(1.0));
  EXPECT_NEAR(t.workpieces(0).grasp_poses(0).m(3), 1.4, 1e-12);
  auto cell = ParseTaskYaml(kYaml, "t.yaml", Context(1.0));
  EXPECT_NEAR(cell.workpieces(0).grasp_poses(0).m(3), 0.4, 1e-12);
}

const char* kText =
    "0\t-1.57\t1.57\t-1.57\t-1.57\t0\n"
    "0.1 -1.57 1.57 -1.57 -1.57 0\n"
    "1\t0\t0\t0.4\t0\t-1\t0\t-0.3\t0\t0\t-1\t0.04\t0\t0\t0\t1\n"
    "1\t0\t0\t0.3\t0\t-1\t0\t0.2\t0\t0\t-1\t0.06\t0\t0\t0\t1\n"
    "\n"
    "1 0 0 0.45 0 -1 0 -0.25 0 0 -1 0.04 0 0 0 1\n"
    "1 0 0 0.35 0 -1 0 0.2 0 0 -1 0.06 0 0 0 1\n";

TEST(TaskText, ParsesThesisFormatInTheBaseFrame) {
  auto t = ParseTaskText(kText, "task.txt", Context(0.5));
  EXPECT_DOUBLE_EQ(t.end().q(0), 0.1);
  ASSERT_EQ(t.workpieces_size(), 2);
  EXPECT_EQ(t.workpieces(0).id(), "wp0");
  EXPECT_EQ(t.workpieces(1).id(), "wp1");
  EXPECT_EQ(t.workpieces(1).type(), "box");
  EXPECT_EQ(t.workpieces(1).symmetry(), 1u);
  EXPECT_NEAR(t.workpieces(0).grasp_poses(0).m(3), 0.9, 1e-12);  // base at x = 0.5
  EXPECT_NEAR(t.workpieces(1).putaway_poses(0).m(3), 0.85, 1e-12);
}

TEST(TaskText, ErrorsNameTheLine) {
  std::string text = kText;
  text.replace(text.find("0.45"), 4, "0.4x");
  std::string err = ErrorOf([&] { ParseTaskText(text, "task.txt", Context()); });
  EXPECT_NE(err.find("task.txt, line 6:"), std::string::npos) << err;
  EXPECT_NE(err.find("'0.4x' is not a number"), std::string::npos) << err;
  EXPECT_NE(err.find("| workpieces[1].grasp_poses[0]"), std::string::npos) << err;

  text = kText;
  text.erase(text.rfind("1 0 0 0.35"));
  err = ErrorOf([&] { ParseTaskText(text, "task.txt", Context()); });
  EXPECT_NE(err.find("no put-down pose"), std::string::npos) << err;

  err = ErrorOf([&] { ParseTaskText("0 0 0 0 0 0\n0 0 0 0 0\n", "task.txt", Context()); });
  EXPECT_NE(err.find("task.txt, line 2:"), std::string::npos) << err;
  EXPECT_NE(err.find("expected 6 numbers, got 5"), std::string::npos) << err;

  text = kText;
  text.replace(text.find("1\t0\t0\t0.3\t"), 1, "0");  // rotation becomes singular
  err = ErrorOf([&] { ParseTaskText(text, "task.txt", Context()); });
  EXPECT_NE(err.find("task.txt, line 4:"), std::string::npos) << err;
  EXPECT_NE(err.find("| workpieces[0].putaway_poses[0]"), std::string::npos) << err;
}

TEST(TaskFile, DetectsFormatFromContentAndExtension) {
  EXPECT_TRUE(LooksLikeTextTask(kText));
  EXPECT_FALSE(LooksLikeTextTask(kYaml));
  std::string dir = ::testing::TempDir();
  auto write = [&](const std::string& name, const std::string& body) {
    std::ofstream(dir + name) << body;
    return dir + name;
  };
  EXPECT_EQ(LoadTaskFile(write("a.task", kText), Context()).workpieces_size(), 2);
  EXPECT_EQ(LoadTaskFile(write("b.task", kYaml), Context()).workpieces_size(), 2);
  EXPECT_EQ(LoadTaskFile(write("c.yaml", kYaml), Context()).workpieces(0).id(), "a");
  std::string err = ErrorOf([&] { LoadTaskFile(dir + "does-not-exist.yaml", Context()); });
  EXPECT_NE(err.find("cannot read"), std::string::npos) << err;
}

}  // namespace
}  // namespace cellplan::client
