// Issue #15 in the collision model: present workpieces as obstacles, fingers at the release width,
// phase-limited allowed pairs, and the validation of all three from the wire and the cell file.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "common/collision/collision_model.h"
#include "common/collision/piece_index.h"
#include "common/collision/present_piece.h"
#include "common/config/cell_file.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/status/status.h"
#include "tests/unit/collision/test_util.h"

namespace cellplan::collision {
namespace {

using kinematics::Joints;

class WorldCheck : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    file_ = new config::CellFile(
        config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml"));
    model_ = CollisionModelFromProto(file_->robot, file_->cell).release();
  }
  static void TearDownTestSuite() {
    delete model_;
    delete file_;
  }
  // The first IK solution of a tool-down pose that is free with open fingers (empty-handed).
  static Joints FreeConfig(const Eigen::Isometry3d& tcp) {
    for (const auto& s : kinematics::SolveIk(model_->robot(), tcp).solutions) {
      if (model_->IsFree(s.q)) return s.q;
    }
    ADD_FAILURE() << "no free IK solution";
    return Joints::Zero();
  }
  static PresentPiece Piece(const std::string& id, const Eigen::Vector3d& at, double yaw = 0) {
    PresentPiece p;
    p.id = id;
    p.pose = testing::ToolDown(at, yaw);
    return p;
  }
  static config::CellFile* file_;
  static CollisionModel* model_;
};
config::CellFile* WorldCheck::file_ = nullptr;
CollisionModel* WorldCheck::model_ = nullptr;

TEST_F(WorldCheck, APresentPieceIsAnObstacleNamedByItsId) {
  const Joints q = FreeConfig(testing::ToolDown({0.40, -0.30, 0.10}));
  std::vector<PresentPiece> pieces{Piece("far", {0.25, -0.40, 0.04}),
                                   Piece("wp7", {0.40, -0.30 + 0.045, 0.10})};  // at a finger
  CheckOptions o;
  o.pieces = &pieces;
  const CollisionResult r = model_->Check(q, o);
  ASSERT_TRUE(r.in_collision);
  EXPECT_EQ(r.body_b, "workpiece:wp7");
  pieces.pop_back();
  EXPECT_FALSE(model_->Check(q, o).in_collision);
  // Only the pieces: a configuration in the post is free of them.
  const auto in_post = kinematics::SolveIk(model_->robot(), testing::ToolDown({0.45, 0.02, 0.25}));
  ASSERT_FALSE(in_post.solutions.empty());
  ASSERT_TRUE(model_->Check(in_post.solutions[0].q).in_collision);
  o.skip_cell = true;
  EXPECT_FALSE(model_->Check(in_post.solutions[0].q, o).in_collision);
}

TEST_F(WorldCheck, FingersAtTheReleaseWidthClearANeighbourTheOpenFingersHit) {
  // Put down at (0.40, 0.35): a neighbour one slot pitch (0.0575) across, along the closing axis.
  const Joints q = FreeConfig(testing::ToolDown({0.40, 0.35, 0.06}));
  std::vector<PresentPiece> pieces{Piece("released", {0.40, 0.35, 0.06}),
                                   Piece("neighbour", {0.40, 0.35 + 0.0575, 0.06})};
  CheckOptions o;
  o.pieces = &pieces;
  const CollisionResult open = model_->Check(q, o);
  ASSERT_TRUE(open.in_collision);
  EXPECT_EQ(open.body_b, "workpiece:neighbour");
  o.released = true;
  const CollisionResult released = model_->Check(q, o);
  EXPECT_FALSE(released.in_collision) << released.body_a << " / " << released.body_b;
  EXPECT_DOUBLE_EQ(model_->cell().gripper.release_width, 0.05);
}

TEST_F(WorldCheck, HeldPieceTouchesItsSupportOnlyInItsPhase) {
  const Joints grasp = FreeConfig(testing::ToolDown({0.40, -0.30, 0.04}));
  const CollisionResult strict = model_->Check(grasp, "box");
  ASSERT_TRUE(strict.in_collision);
  EXPECT_EQ(strict.body_a, "held:box");
  EXPECT_EQ(strict.body_b, "tray");
  CheckOptions o;
  o.holding = "box";
  o.allow_phases = PhaseBit(v1::SEGMENT_KIND_GRASP_RETREAT);
  EXPECT_FALSE(model_->Check(grasp, o).in_collision);
  o.allow_phases = PhaseBit(v1::SEGMENT_KIND_PUT_APPROACH);  // the tray pair is not a put-down's
  EXPECT_TRUE(model_->Check(grasp, o).in_collision);
  o.allow_phases = PhaseBit(v1::SEGMENT_KIND_TRANSFER);
  EXPECT_TRUE(model_->Check(grasp, o).in_collision);

  const Joints put = FreeConfig(testing::ToolDown({0.40, 0.35, 0.06}));
  EXPECT_EQ(model_->Check(put, "box").body_b, "fixture");
  o.allow_phases = PhaseBit(v1::SEGMENT_KIND_PUT_APPROACH);
  EXPECT_FALSE(model_->Check(put, o).in_collision);
}

// The broad phase (piece_index.h, CheckOptions.piece_index) and its cheap rejection change no
// answer: the same verdict and the same bodies named as the plain loop over every piece, for
// configurations among 50 pieces (a full tray and part of the fixture), empty-handed, released
// and holding.
TEST_F(WorldCheck, ThePieceIndexGivesTheAnswersOfThePlainLoop) {
  std::vector<PresentPiece> pieces;
  for (int i = 0; i < 40; ++i)  // the tray, 7 x 6 cm apart, yaws varied
    pieces.push_back(Piece("t" + std::to_string(i), {0.17 + 0.07 * (i % 7), -0.47 + 0.065 * (i / 7), 0.04}, 0.3 * i));
  for (int i = 0; i < 10; ++i)  // fixture slots
    pieces.push_back(Piece("f" + std::to_string(i), {0.22 + 0.06 * (i % 5), 0.19875 + 0.0575 * (i / 5), 0.06}));
  const PieceIndex index = model_->IndexPieces(pieces);
  ASSERT_EQ(index.size(), pieces.size());
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Joints> qs;
  while (qs.size() < 1500) {
    // Tool-down poses over the pieces, low enough to touch them or pass close by.
    const bool tray = u(rng) < 0.7;
    const Eigen::Vector3d at(0.14 + 0.48 * u(rng), tray ? -0.5 + 0.4 * u(rng) : 0.18 + 0.3 * u(rng),
                             0.03 + 0.15 * u(rng));
    for (const auto& s : kinematics::SolveIk(model_->robot(), testing::ToolDown(at, 6.3 * u(rng))).solutions)
      qs.push_back(s.q);
  }
  for (int k = 0; k < 300; ++k) {  // and anywhere
    Joints q;
    for (int j = 0; j < 6; ++j) q[j] = -M_PI + 2 * M_PI * u(rng);
    qs.push_back(q);
  }
  int piece_hits = 0, free = 0;
  for (const Joints& q : qs) {
    for (int mode = 0; mode < 3; ++mode) {
      CheckOptions plain;
      plain.pieces = &pieces;
      plain.holding = mode == 2 ? "box" : "";
      plain.released = mode == 1;
      CheckOptions indexed = plain;
      indexed.piece_index = &index;
      for (bool skip_cell : {false, true}) {
        plain.skip_cell = indexed.skip_cell = skip_cell;
        const CollisionResult a = model_->Check(q, plain), b = model_->Check(q, indexed);
        ASSERT_EQ(a.in_collision, b.in_collision) << a.body_a << "/" << a.body_b;
        ASSERT_EQ(a.body_a, b.body_a);
        ASSERT_EQ(a.body_b, b.body_b);
        piece_hits += a.body_b.rfind("workpiece:", 0) == 0;
        free += !a.in_collision;
      }
    }
  }
  // Both verdicts occur often, so the comparison means something.
  EXPECT_GT(piece_hits, 1000);
  EXPECT_GT(free, 1000);
  // An index of other pieces is refused, not trusted.
  std::vector<PresentPiece> fewer(pieces.begin(), pieces.begin() + 3);
  CheckOptions wrong;
  wrong.pieces = &fewer;
  wrong.piece_index = &index;
  EXPECT_THROW(model_->Check(qs[0], wrong), StatusError);
}

TEST(PieceIndex, QueryFindsExactlyTheOverlappingBoxes) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const int n : {0, 1, 3, 4, 5, 17, 64, 300}) {
    std::vector<AxisBox> boxes;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d c(u(rng), u(rng), 0.2 * u(rng)), h = 0.05 * (Eigen::Vector3d::Ones() + Eigen::Vector3d(u(rng), u(rng), u(rng)));
      boxes.push_back({c - h, c + h});
    }
    const PieceIndex index(boxes);
    for (int t = 0; t < 200; ++t) {
      const Eigen::Vector3d c(u(rng), u(rng), u(rng)), h = 0.2 * (Eigen::Vector3d::Ones() + Eigen::Vector3d(u(rng), u(rng), u(rng)));
      const AxisBox q{c - h, c + h};
      const double margin = t % 2 ? 0.005 : 0.0;
      std::vector<int> got, want;
      index.Query(q, margin, &got);
      for (int i = 0; i < n; ++i)
        if (BoxesOverlap(q, boxes[i], margin)) want.push_back(i);
      std::sort(got.begin(), got.end());
      ASSERT_EQ(got, want) << n << " boxes, query " << t;
    }
  }
}

// The sphere-level rejection after the index (PieceIndex::SpheresNear, for links with covering
// spheres) never calls a sphere apart from a piece it comes within the margin of: random spheres
// against random turned boxes, the exact distance to the turned box as the reference. It does
// reject most of the spheres whose boxes overlap, or it would buy nothing. (That it changes no
// answer of Check is ThePieceIndexGivesTheAnswersOfThePlainLoop, on the real UR5's links.)
TEST(PieceIndex, SpheresNearNeverMissesASphereWithinTheMargin) {
  std::mt19937_64 rng(1515);
  std::uniform_real_distribution<double> u(-1, 1);
  const double margin = 0.005;
  int near = 0, rejected = 0, box_overlap = 0;
  for (int t = 0; t < 400; ++t) {
    // A piece: a box turned anyhow, its cell-frame box as IndexPieces builds it.
    const Eigen::Vector3d half(0.025 + 0.02 * u(rng), 0.015 + 0.01 * u(rng), 0.01 + 0.005 * u(rng));
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    pose.translation() = 0.1 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d h = pose.linear().cwiseAbs() * half;
    const PieceIndex index({{pose.translation() - h, pose.translation() + h}});
    // A few spheres near it, and a padding entry that must never count.
    const int n = 1 + t % 9;
    Eigen::Matrix3Xd c(3, n + 1);
    Eigen::ArrayXd r(n + 1);
    bool want = false;
    for (int k = 0; k < n; ++k) {
      c.col(k) = pose.translation() + 0.09 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      r[k] = 0.005 + 0.02 * (1 + u(rng));
      const Eigen::Vector3d local = pose.inverse() * Eigen::Vector3d(c.col(k));
      const double d = (local - local.cwiseMax(-half).cwiseMin(half)).norm();  // to the turned box
      want = want || d <= r[k] + margin;
    }
    c.col(n) = pose.translation();
    r[n] = -1e30;
    const bool got = index.SpheresNear(0, c, r, margin);
    if (want) ASSERT_TRUE(got) << "a sphere within the margin was called apart, case " << t;
    near += want;
    Eigen::Vector3d lo = c.leftCols(n).col(0), hi = lo;
    for (int k = 0; k < n; ++k) {
      lo = lo.cwiseMin(Eigen::Vector3d(c.col(k)) - Eigen::Vector3d::Constant(r[k]));
      hi = hi.cwiseMax(Eigen::Vector3d(c.col(k)) + Eigen::Vector3d::Constant(r[k]));
    }
    if (!want && BoxesOverlap({lo, hi}, index.box(0), margin)) {
      ++box_overlap;
      rejected += !got;
    }
  }
  EXPECT_GT(near, 100);
  EXPECT_GT(box_overlap, 50);
  EXPECT_GT(rejected, box_overlap / 3);
}

// Which pairs a phase mask leaves (CollisionModel::SamePairs): the open gripper's checks are the
// same under every grasp phase (the demo's phase-limited pairs are the held piece's), the held
// piece's are not.
TEST_F(WorldCheck, SamePairsTellsWhichPhasesChangeNothing) {
  const uint32_t approach = PhaseBit(v1::SEGMENT_KIND_GRASP_APPROACH),
                 retreat = PhaseBit(v1::SEGMENT_KIND_GRASP_RETREAT),
                 put_in = PhaseBit(v1::SEGMENT_KIND_PUT_APPROACH),
                 put_out = PhaseBit(v1::SEGMENT_KIND_PUT_RETREAT);
  EXPECT_TRUE(model_->SamePairs("", approach, put_out));
  EXPECT_TRUE(model_->SamePairs("", retreat | put_in, 0));
  EXPECT_TRUE(model_->SamePairs("box", put_out, 0));
  EXPECT_FALSE(model_->SamePairs("box", retreat, 0));
  EXPECT_FALSE(model_->SamePairs("box", retreat, put_in));
  EXPECT_TRUE(model_->SamePairs("box", retreat, retreat | put_out));
  // And the answers agree: the grasp on the tray is free holding under the retreat's pairs only.
  const Joints grasp = FreeConfig(testing::ToolDown({0.40, -0.30, 0.04}));
  CheckOptions o;
  o.holding = "box";
  o.allow_phases = retreat;
  EXPECT_FALSE(model_->Check(grasp, o).in_collision);
  o.allow_phases = put_in;
  EXPECT_TRUE(model_->Check(grasp, o).in_collision);
  EXPECT_THROW(model_->SamePairs("sphere", 0, 0), StatusError);
  EXPECT_THROW(model_->SamePairs("", kPhaseMasks, 0), StatusError);
}

TEST(PresentPieces, BadElementsNameTheirField) {
  CellModel cell;
  WorkpieceType t;
  t.name = "box";
  t.shape.box_size = {0.05, 0.03, 0.02};
  cell.workpiece_types.push_back(t);
  google::protobuf::RepeatedPtrField<v1::PresentWorkpiece> msg;
  const auto add = [&](const std::string& id, const std::string& type) {
    v1::PresentWorkpiece* w = msg.Add();
    w->set_id(id);
    w->set_type(type);
    const Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) w->mutable_pose()->add_m(m(r, c));
    return w;
  };
  const auto field_of = [&] {
    try {
      PresentPiecesFromProto(msg, cell, "segment.present");
    } catch (const StatusError& e) {
      return e.status().field;
    }
    return std::string("(accepted)");
  };
  add("a", "box");
  EXPECT_EQ(PresentPiecesFromProto(msg, cell, "segment.present").size(), 1u);
  add("b", "cylinder");
  EXPECT_EQ(field_of(), "segment.present[1].type");
  msg.Mutable(1)->set_type("box");
  msg.Mutable(1)->mutable_pose()->set_m(0, 2.0);  // not a rotation
  EXPECT_EQ(field_of(), "segment.present[1].pose");
  msg.Mutable(1)->mutable_pose()->set_m(0, 1.0);
  msg.Mutable(1)->set_id("");
  EXPECT_EQ(field_of(), "segment.present[1].id");
  msg.Mutable(1)->set_id("b");
  while (msg.size() <= kMaxPresentPieces) add("x", "box");
  EXPECT_EQ(field_of(), "segment.present");
}

TEST(PhasedPairs, CellFileAndWireValidation) {
  const std::string yaml = R"(
robot: {preset: ur5}
gripper: {length: 0.15, open_width: 0.08, closed_width: 0.03, release_width: 0.04}
obstacles:
  - {name: tray, box: [0.4, 0.3, 0.03], pose: {xyz: [0.4, -0.3, 0.015]}}
workpiece_types:
  - {name: box, box: [0.05, 0.03, 0.02]}
allowed_collisions:
  - [base, tray]
  - {pair: [held, tray], during: [grasp_retreat, put_retreat]}
contact_zone: 0.006
)";
  const config::CellFile f = config::ParseCellYaml(yaml, "", "t.yaml");
  ASSERT_EQ(f.cell.allowed_collisions_size(), 2);
  EXPECT_EQ(f.cell.allowed_collisions(0).during_size(), 0);
  ASSERT_EQ(f.cell.allowed_collisions(1).during_size(), 2);
  EXPECT_EQ(f.cell.allowed_collisions(1).during(0), v1::SEGMENT_KIND_GRASP_RETREAT);
  const CellModel cell = CellFromProto(f.cell);
  ASSERT_EQ(cell.allowed_collisions.size(), 1u);
  ASSERT_EQ(cell.phased_collisions.size(), 1u);
  EXPECT_EQ(cell.phased_collisions[0].kinds,
            (1u << v1::SEGMENT_KIND_GRASP_RETREAT) | (1u << v1::SEGMENT_KIND_PUT_RETREAT));
  EXPECT_EQ(cell.phased_collisions[0].index, 1);
  EXPECT_DOUBLE_EQ(cell.gripper.release_width, 0.04);
  EXPECT_DOUBLE_EQ(cell.contact_zone, 0.006);

  const auto yaml_error = [](const std::string& text) {
    try {
      config::ParseCellYaml(text, "", "t.yaml");
    } catch (const StatusError& e) {
      return e.status().message;
    }
    return std::string("(accepted)");
  };
  std::string bad = yaml;
  bad.replace(bad.find("put_retreat"), 11, "carrying");
  EXPECT_NE(yaml_error(bad).find("unknown segment kind 'carrying'"), std::string::npos)
      << yaml_error(bad);

  const auto wire_field = [](const v1::CellModel& msg) {
    try {
      CellFromProto(msg);
    } catch (const StatusError& e) {
      return e.status().field;
    }
    return std::string("(accepted)");
  };
  v1::CellModel msg = f.cell;
  msg.mutable_allowed_collisions(1)->add_during(static_cast<v1::SegmentKind>(17));
  EXPECT_EQ(wire_field(msg), "cell.allowed_collisions[1].during[2]");
  msg = f.cell;
  msg.mutable_gripper()->set_release_width(0.09);  // wider than open
  EXPECT_EQ(wire_field(msg), "cell.gripper.release_width");
  msg.mutable_gripper()->set_release_width(0.02);  // narrower than closed
  EXPECT_EQ(wire_field(msg), "cell.gripper.release_width");
  msg = f.cell;
  msg.set_contact_zone(0.001);  // below the 5 mm margin
  EXPECT_EQ(wire_field(msg), "cell.contact_zone");
  msg = f.cell;
  msg.mutable_gripper()->clear_release_width();  // default: closed + 2 margin + 5 mm
  EXPECT_DOUBLE_EQ(CellFromProto(msg).gripper.release_width, 0.045);
  // A phase-limited pair naming no body is refused like any other pair.
  msg = f.cell;
  msg.mutable_allowed_collisions(1)->set_b("trey");
  EXPECT_THROW(CollisionModelFromProto(f.robot, msg), StatusError);
}

}  // namespace
}  // namespace cellplan::collision
