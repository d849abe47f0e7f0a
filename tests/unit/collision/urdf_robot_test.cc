// A robot read from a URDF: its collision bodies, a gripper link as rigid geometry, and the errors
// bad URDFs get (each naming the element at fault).
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "common/collision/collision_model.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "common/status/status.h"
#include "tests/support/ur_robots.h"

namespace cellplan::collision {
namespace {

namespace fs = std::filesystem;

std::string Ur5Urdf() {
  std::ifstream in(testing::RobotsDir() + "/ur5.urdf");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// Writes `urdf` beside the real one's meshes and loads it; returns the error message or "".
std::string LoadError(const std::string& urdf, const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / (name + ".urdf");
  std::ofstream(p) << urdf;
  config::UrdfRobotSource src = testing::UrSource("ur5");
  src.urdf_path = p.string();
  v1::RobotModel msg;
  try {
    config::LoadUrdfRobot(src, "robot.urdf", &msg);
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "robot.urdf");
    return e.status().message;
  }
  return "";
}

// The real UR5 with a rigid gripper link fixed to tool0 (`collision`: its <collision> body),
// written to `file` beside the real one's meshes and loaded.
v1::RobotModel Ur5WithGripperLink(const std::string& collision, const fs::path& file) {
  const std::string urdf = Replace(
      Ur5Urdf(), "</robot>",
      "  <link name=\"gripper_body\"><collision>" + collision + "</collision></link>\n"
      "  <joint name=\"tool0-gripper\" type=\"fixed\"><parent link=\"tool0\"/>"
      "<child link=\"gripper_body\"/><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/></joint>\n</robot>");
  std::ofstream(file) << urdf;
  config::UrdfRobotSource src = testing::UrSource("ur5");
  src.urdf_path = file.string();
  v1::RobotModel msg;
  config::LoadUrdfRobot(src, "robot.urdf", &msg);
  return msg;
}

TEST(UrdfRobot, BodiesAreTheUrdfLinks) {
  const auto model = CollisionModelFromProto(testing::LoadUrRobot("ur5"), v1::CellModel());
  std::vector<std::string> names = model->BodyNames();
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"base_link_inertia", "forearm_link", "shoulder_link",
                                             "upper_arm_link", "wrist_1_link", "wrist_2_link",
                                             "wrist_3_link"}));
}

TEST(UrdfRobot, FoldedArmSelfCollidesWithLinkNames) {
  const auto model = CollisionModelFromProto(testing::LoadUrRobot("ur5"), v1::CellModel());
  // Elbow folded flat: the forearm lies on the upper arm's housing... the wrist comes back to the base.
  kinematics::Joints folded;
  folded << 0, -M_PI / 2, 3.0, -0.3, 0, 0;
  const CollisionResult r = model->Check(folded);
  EXPECT_TRUE(r.in_collision);
  EXPECT_TRUE(r.self_collision);
  EXPECT_FALSE(r.body_a.empty());
  kinematics::Joints up;
  up << 0, -M_PI / 2, 0, -M_PI / 2, 0, 0;
  EXPECT_FALSE(model->Check(up).in_collision) << model->Check(up).body_a << "/" << model->Check(up).body_b;
}

// A gripper body in the URDF (fixed to tool0) is rigid geometry of the robot; the cell's gripper
// block adds its fingers; both count.
TEST(UrdfRobot, GripperLinkIsRigidGeometry) {
  const v1::RobotModel msg = Ur5WithGripperLink(
      "<origin xyz=\"0 0 0.05\" rpy=\"0 0 0\"/><geometry><box size=\"0.06 0.06 0.1\"/></geometry>",
      fs::path(::testing::TempDir()) / "ur5_gripper.urdf");
  const kinematics::RobotModel robot = kinematics::RobotFromProto(msg);

  kinematics::Joints q;
  q << 0.3, -1.2, 1.4, -1.7, -1.57, 0;
  // A small block 0.08 m out along the tool axis: inside the gripper body's reach (0..0.1 m).
  const Eigen::Isometry3d flange = kinematics::LinkFrames(robot, q)[kinematics::kFlangeFrame];
  v1::CellModel cell;
  auto* o = cell.add_obstacles();
  o->set_name("block");
  o->mutable_shape()->mutable_box()->set_x(0.02);
  o->mutable_shape()->mutable_box()->set_y(0.02);
  o->mutable_shape()->mutable_box()->set_z(0.02);
  kinematics::PoseToProto(flange * Eigen::Translation3d(0, 0, 0.08), o->mutable_pose());
  const CollisionResult hit = CollisionModelFromProto(msg, cell)->Check(q);
  EXPECT_TRUE(hit.in_collision);
  EXPECT_EQ(hit.body_a, "gripper_body");
  EXPECT_EQ(hit.body_b, "block");
  // Without the gripper link the same block is free.
  EXPECT_FALSE(CollisionModelFromProto(testing::LoadUrRobot("ur5"), cell)->Check(q).in_collision);
  // With the cell's gripper block too: fingers and the URDF body are both there.
  cell.mutable_gripper()->set_length(0.15);
  cell.mutable_gripper()->set_open_width(0.08);
  const auto both = CollisionModelFromProto(msg, cell);
  const auto names = both->BodyNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "gripper_body"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "gripper.finger_left"), names.end());
}

// A gripper link whose collision is an OBJ or a COLLADA (DAE) mesh (vendors ship both): read with
// assimp by the loader, scaled as the URDF says, sent as STL, checked like any link mesh.
TEST(UrdfRobot, ObjAndDaeMeshesAreRead) {
  // A cube of 0.06 m edge centred on its origin (symmetric: no up-axis convention can move it).
  const double h = 0.03;
  std::vector<std::array<double, 3>> v;
  for (int i = 0; i < 8; ++i) v.push_back({i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h});
  const int tri[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                          {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  std::ostringstream obj, pos, idx;
  for (const auto& p : v) {
    obj << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
    pos << p[0] << " " << p[1] << " " << p[2] << " ";
  }
  for (const auto& t : tri) {
    obj << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
    idx << t[0] << " " << t[1] << " " << t[2] << " ";
  }
  const std::string dae =
      "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      "<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\n"
      "<asset><unit name=\"meter\" meter=\"1\"/><up_axis>Y_UP</up_axis></asset>\n"
      "<library_geometries><geometry id=\"cube\"><mesh>\n"
      "<source id=\"pos\"><float_array id=\"pos-a\" count=\"24\">" + pos.str() + "</float_array>\n"
      "<technique_common><accessor source=\"#pos-a\" count=\"8\" stride=\"3\"><param name=\"X\" "
      "type=\"float\"/><param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/>"
      "</accessor></technique_common></source>\n"
      "<vertices id=\"vtx\"><input semantic=\"POSITION\" source=\"#pos\"/></vertices>\n"
      "<triangles count=\"12\"><input semantic=\"VERTEX\" source=\"#vtx\" offset=\"0\"/><p>" +
      idx.str() + "</p></triangles>\n</mesh></geometry></library_geometries>\n"
      "<library_visual_scenes><visual_scene id=\"s\"><node id=\"n\"><instance_geometry url=\"#cube\"/>"
      "</node></visual_scene></library_visual_scenes>\n"
      "<scene><instance_visual_scene url=\"#s\"/></scene>\n</COLLADA>\n";
  const fs::path dir = fs::path(::testing::TempDir());
  std::ofstream(dir / "gripper_cube.obj") << obj.str();
  std::ofstream(dir / "gripper_cube.dae") << dae;

  kinematics::Joints q;
  q << 0.3, -1.2, 1.4, -1.7, -1.57, 0;
  for (const std::string ext : {"obj", "dae"}) {
    SCOPED_TRACE(ext);
    // Scaled to 0.06 x 0.06 x 0.12 and centred 0.06 m out along the tool axis: 0 .. 0.12 m.
    const v1::RobotModel msg = Ur5WithGripperLink(
        "<origin xyz=\"0 0 0.06\" rpy=\"0 0 0\"/>"
        "<geometry><mesh filename=\"gripper_cube." + ext + "\" scale=\"1 1 2\"/></geometry>",
        dir / ("ur5_gripper_" + ext + ".urdf"));
    const kinematics::RobotModel robot = kinematics::RobotFromProto(msg);
    const Eigen::Isometry3d flange = kinematics::LinkFrames(robot, q)[kinematics::kFlangeFrame];
    // A 0.01 m block on the tool axis across the scaled mesh's far face at 0.12 m (unscaled: 0.09 m),
    // and 10 mm clear of it at 0.135 m.
    const auto block_at = [&](double z) {
      v1::CellModel cell;
      cell.set_no_safety_margin(true);
      auto* o = cell.add_obstacles();
      o->set_name("block");
      o->mutable_shape()->mutable_box()->set_x(0.01);
      o->mutable_shape()->mutable_box()->set_y(0.01);
      o->mutable_shape()->mutable_box()->set_z(0.01);
      kinematics::PoseToProto(flange * Eigen::Translation3d(0, 0, z), o->mutable_pose());
      return CollisionModelFromProto(msg, cell)->Check(q);
    };
    const CollisionResult hit = block_at(0.12);
    EXPECT_TRUE(hit.in_collision);
    EXPECT_EQ(hit.body_a, "gripper_body");
    EXPECT_EQ(hit.body_b, "block");
    EXPECT_FALSE(block_at(0.135).in_collision) << block_at(0.135).body_a;
  }
}

TEST(UrdfRobot, MissingMeshNamesLinkAndFile) {
  const std::string why = LoadError(
      Replace(Ur5Urdf(), "ur5/collision/forearm.stl", "ur5/collision/no_such_forearm.stl"), "missing");
  EXPECT_NE(why.find("link 'forearm_link' collision[0]"), std::string::npos) << why;
  EXPECT_NE(why.find("no_such_forearm.stl"), std::string::npos) << why;
  EXPECT_NE(why.find("cannot read"), std::string::npos) << why;
}

TEST(UrdfRobot, UnknownPackageNamesLinkAndPackage) {
  const std::string why = LoadError(
      Replace(Ur5Urdf(), "package://ur_description/meshes/ur5/collision/wrist2.stl",
              "package://vendor_arm/meshes/wrist2.stl"),
      "unknown_package");
  EXPECT_NE(why.find("link 'wrist_2_link'"), std::string::npos) << why;
  EXPECT_NE(why.find("unknown package 'vendor_arm'"), std::string::npos) << why;
}

TEST(UrdfRobot, CycleNamesTheJoint) {
  const std::string why = LoadError(
      Replace(Ur5Urdf(), "</robot>",
              "  <joint name=\"loop_back\" type=\"fixed\"><parent link=\"tool0\"/>"
              "<child link=\"base_link\"/></joint>\n</robot>"),
      "cycle");
  EXPECT_NE(why.find("loop_back"), std::string::npos) << why;
  EXPECT_NE(why.find("cycle"), std::string::npos) << why;
}

TEST(UrdfRobot, TwoParentsNamesTheJoint) {
  const std::string why = LoadError(
      Replace(Ur5Urdf(), "</robot>",
              "  <joint name=\"second_parent\" type=\"fixed\"><parent link=\"base_link\"/>"
              "<child link=\"forearm_link\"/></joint>\n</robot>"),
      "two_parents");
  EXPECT_NE(why.find("second_parent"), std::string::npos) << why;
  EXPECT_NE(why.find("forearm_link"), std::string::npos) << why;
}

TEST(UrdfRobot, NonRevoluteJointInChainNamesIt) {
  const std::string urdf = Replace(Ur5Urdf(), "<joint name=\"wrist_2_joint\" type=\"revolute\">",
                                   "<joint name=\"wrist_2_joint\" type=\"prismatic\">");
  const std::string why = LoadError(urdf, "prismatic");
  EXPECT_NE(why.find("joint 'wrist_2_joint' is prismatic"), std::string::npos) << why;
}

TEST(UrdfRobot, UnknownTipLinkIsNamed) {
  config::UrdfRobotSource src = testing::UrSource("ur5");
  src.tip_link = "tool9";
  v1::RobotModel msg;
  try {
    config::LoadUrdfRobot(src, "robot.urdf", &msg);
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "robot.urdf.tip_link");
    EXPECT_NE(e.status().message.find("tool9"), std::string::npos);
  }
}

TEST(UrdfRobot, NotXmlIsAnErrorWithLine) {
  const std::string why = LoadError("<robot name=\"x\"><link name=\"a\"></robot>", "not_xml");
  EXPECT_NE(why.find("not valid XML"), std::string::npos) << why;
}

TEST(UrdfRobot, PlansNameTheUrdfRobot) {
  for (const char* name : {"ur5", "ur10"}) {
    EXPECT_EQ(kinematics::RobotFromProto(testing::LoadUrRobot(name), "robot").model, name);
  }
}

TEST(UrdfRobot, OverlongRobotNameIsNamed) {
  const std::string why =
      LoadError(Replace(Ur5Urdf(), "<robot name=\"ur5\">", "<robot name=\"" + std::string(129, 'r') + "\">"),
                "long_name");
  EXPECT_NE(why.find("<robot name> is 129 bytes long"), std::string::npos) << why;
}

TEST(UrdfRobot, OverlongRobotNameOnTheWireIsNamed) {
  v1::RobotModel msg = testing::LoadUrRobot("ur5");
  msg.mutable_chain()->set_robot_name(std::string(129, 'r'));
  try {
    kinematics::RobotFromProto(msg, "robot");
    ADD_FAILURE() << "a 129-byte robot name was accepted";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "robot.chain.robot_name") << e.what();
  }
}

}  // namespace
}  // namespace cellplan::collision
