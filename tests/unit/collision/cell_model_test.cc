#include "common/collision/cell_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/status/status.h"
#include "tests/unit/collision/test_util.h"

namespace cellplan::collision {
namespace {

using testing::AsciiStl;
using testing::BinaryStl;
using testing::Tetrahedron;
using testing::WriteFile;

v1::CellModel OneBoxCell() {
  v1::CellModel cell;
  auto* o = cell.add_obstacles();
  o->set_name("block");
  o->mutable_shape()->mutable_box()->set_x(0.1);
  o->mutable_shape()->mutable_box()->set_y(0.2);
  o->mutable_shape()->mutable_box()->set_z(0.3);
  return cell;
}

// Runs `f`, expects INVALID_ARGUMENT naming `field`, returns the message.
template <typename F>
std::string ExpectInvalid(F f, const std::string& field) {
  try {
    f();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field, field) << e.what();
    return e.status().message;
  }
  ADD_FAILURE() << "no error for " << field;
  return "";
}

TEST(CellFromProto, ConvertsBoxAndDefaultsMargin) {
  const CellModel cell = CellFromProto(OneBoxCell());
  ASSERT_EQ(cell.obstacles.size(), 1u);
  EXPECT_EQ(cell.obstacles[0].name, "block");
  EXPECT_EQ(cell.obstacles[0].shape.kind, Shape::Kind::kBox);
  EXPECT_DOUBLE_EQ(cell.obstacles[0].shape.box_size.y(), 0.2);
  EXPECT_DOUBLE_EQ(cell.safety_margin, 0.005);
  EXPECT_TRUE(cell.obstacles[0].pose.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(CellFromProto, MarginSettings) {
  v1::CellModel msg = OneBoxCell();
  msg.set_safety_margin(0.01);
  EXPECT_DOUBLE_EQ(CellFromProto(msg).safety_margin, 0.01);
  msg.set_no_safety_margin(true);
  EXPECT_DOUBLE_EQ(CellFromProto(msg).safety_margin, 0.0);
  msg.set_no_safety_margin(false);
  msg.set_safety_margin(-0.001);
  ExpectInvalid([&] { CellFromProto(msg); }, "cell.safety_margin");
  msg.set_safety_margin(NAN);
  ExpectInvalid([&] { CellFromProto(msg); }, "cell.safety_margin");
}

TEST(CellFromProto, RejectsBadSizes) {
  v1::CellModel msg = OneBoxCell();
  msg.mutable_obstacles(0)->mutable_shape()->mutable_box()->set_y(-1);
  ExpectInvalid([&] { CellFromProto(msg); }, "cell.obstacles[0].shape.box.y");
  msg.mutable_obstacles(0)->mutable_shape()->mutable_box()->set_y(NAN);
  ExpectInvalid([&] { CellFromProto(msg); }, "cell.obstacles[0].shape.box.y");
  msg.mutable_obstacles(0)->mutable_shape()->mutable_cylinder()->set_radius(0.1);
  ExpectInvalid([&] { CellFromProto(msg); }, "cell.obstacles[0].shape.cylinder.length");
  msg.mutable_obstacles(0)->mutable_shape()->mutable_sphere()->set_radius(INFINITY);
  ExpectInvalid([&] { CellFromProto(msg); }, "cell.obstacles[0].shape.sphere.radius");
}

TEST(CellFromProto, RejectsMissingShapeDuplicateNameAndBadPose) {
  v1::CellModel msg = OneBoxCell();
  msg.add_obstacles()->set_name("nothing");
  const std::string why = ExpectInvalid([&] { CellFromProto(msg); }, "cell.obstacles[1].shape");
  EXPECT_NE(why.find("missing shape"), std::string::npos) << why;

  msg = OneBoxCell();
  *msg.add_obstacles() = msg.obstacles(0);
  EXPECT_NE(ExpectInvalid([&] { CellFromProto(msg); }, "cell.obstacles[1].name").find("duplicate"),
            std::string::npos);

  msg = OneBoxCell();
  for (int i = 0; i < 16; ++i) msg.mutable_obstacles(0)->mutable_pose()->add_m(i % 5 == 0 ? 2 : 0);
  ExpectInvalid([&] { CellFromProto(msg); }, "cell.obstacles[0].pose");
}

// A pair limited to phases (issue #15) is kept apart from the unconditional ones, with its kinds;
// an unknown kind is refused naming the entry.
TEST(CellFromProto, PhaseLimitedPairsKeepTheirKinds) {
  v1::CellModel msg = OneBoxCell();
  auto* pair = msg.add_allowed_collisions();
  pair->set_a("held");
  pair->set_b("table");
  pair->add_during(v1::SEGMENT_KIND_GRASP_RETREAT);
  pair->add_during(v1::SEGMENT_KIND_PUT_APPROACH);
  const CellModel cell = CellFromProto(msg);
  EXPECT_TRUE(cell.allowed_collisions.empty());
  ASSERT_EQ(cell.phased_collisions.size(), 1u);
  EXPECT_EQ(cell.phased_collisions[0].a, "held");
  EXPECT_EQ(cell.phased_collisions[0].b, "table");
  EXPECT_EQ(cell.phased_collisions[0].kinds,
            (1u << v1::SEGMENT_KIND_GRASP_RETREAT) | (1u << v1::SEGMENT_KIND_PUT_APPROACH));
  EXPECT_EQ(cell.phased_collisions[0].index, 0);
  pair->add_during(static_cast<v1::SegmentKind>(17));
  const std::string why =
      ExpectInvalid([&] { CellFromProto(msg); }, "cell.allowed_collisions[0].during[2]");
  EXPECT_NE(why.find("unknown segment kind"), std::string::npos) << why;
  pair->clear_during();
  EXPECT_EQ(CellFromProto(msg).allowed_collisions.size(), 1u);
  EXPECT_TRUE(CellFromProto(msg).phased_collisions.empty());
}

TEST(CellFromProto, RejectsBadGripper) {
  v1::CellModel msg = OneBoxCell();
  msg.mutable_gripper()->set_length(0.15);
  msg.mutable_gripper()->set_open_width(0.03);
  msg.mutable_gripper()->set_closed_width(0.08);
  ExpectInvalid([&] { CellFromProto(msg); }, "cell.gripper.closed_width");
  msg.mutable_gripper()->set_length(-0.1);
  ExpectInvalid([&] { CellFromProto(msg); }, "cell.gripper.length");
}

// Services never open a file a request names (issue 13): a path is refused before anything touches
// the file system, whatever it names (a missing file, /etc/shadow, /dev/zero).
TEST(CellFromProto, MeshPathIsRefusedWithoutOpeningIt) {
  v1::CellModel msg = OneBoxCell();
  msg.add_obstacles()->set_name("b");
  *msg.mutable_obstacles(1)->mutable_shape() = msg.obstacles(0).shape();
  auto* o = msg.add_obstacles();
  o->set_name("scan");
  for (const char* path : {"/nonexistent/x.stl", "/etc/shadow", "/dev/zero"}) {
    o->mutable_shape()->mutable_mesh()->set_path(path);
    const std::string why =
        ExpectInvalid([&] { CellFromProto(msg); }, "cell.obstacles[2].shape.mesh.path");
    EXPECT_NE(why.find("not accepted on the wire"), std::string::npos) << why;
    EXPECT_EQ(why.find("No such file"), std::string::npos) << why;  // nothing was probed
  }
  // Bytes beside a path do not make the path acceptable.
  o->mutable_shape()->mutable_mesh()->set_stl(AsciiStl(Tetrahedron(0.1, 0.1)));
  ExpectInvalid([&] { CellFromProto(msg); }, "cell.obstacles[2].shape.mesh.path");

  o->mutable_shape()->mutable_mesh()->set_path("");
  o->mutable_shape()->mutable_mesh()->set_stl("this is not an stl file at all");
  ExpectInvalid([&] { CellFromProto(msg); }, "cell.obstacles[2].shape.mesh.stl");
}

TEST(Stl, LoadsAsciiAndBinaryBytes) {
  const TriangleMesh tet = Tetrahedron(0.1, 0.2);
  for (const TriangleMesh& m :
       {LoadStlBytes(AsciiStl(tet), 1, "c"), LoadStlBytes(BinaryStl(tet), 2.0, "d"),
        LoadStlBytes(ToBinaryStl(tet), 1, "e"), LoadMeshBytes(AsciiStl(tet), "stl", 1, "f")}) {
    EXPECT_EQ(m.triangles.size(), 4u);
    Eigen::Vector3d hi = Eigen::Vector3d::Constant(-1);
    for (const auto& v : m.vertices) hi = hi.cwiseMax(v);
    EXPECT_TRUE(hi.isApprox(Eigen::Vector3d(0.1, 0.1, 0.2), 1e-6) ||
                hi.isApprox(Eigen::Vector3d(0.2, 0.2, 0.4), 1e-6))
        << hi.transpose();
  }
}

TEST(Stl, EmptyAndNegativeScaleAreErrors) {
  ExpectInvalid([] { LoadStlBytes("", 1, "m"); }, "m");
  ExpectInvalid([] { LoadStlBytes(AsciiStl(Tetrahedron(1, 1)), -1, "m"); }, "m");
}

TEST(LinkMeshes, ValidatesLinkIndex) {
  v1::RobotModel robot;
  auto* lm = robot.add_link_meshes();
  lm->set_link(7);
  lm->mutable_mesh()->set_stl(AsciiStl(Tetrahedron(0.1, 0.1)));
  ExpectInvalid([&] { LinkMeshesFromProto(robot); }, "robot.link_meshes[0].link");
  lm->set_link(3);
  const auto meshes = LinkMeshesFromProto(robot);
  ASSERT_EQ(meshes.size(), 1u);
  EXPECT_EQ(meshes[0].link, 3);
  *robot.add_link_meshes() = *lm;
  ExpectInvalid([&] { LinkMeshesFromProto(robot); }, "robot.link_meshes[1].link");
}

}  // namespace
}  // namespace cellplan::collision
