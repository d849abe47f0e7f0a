// The data the viewer page embeds: sample times, joint values and link poses against the C++
// kinematics, workpiece events, the robot's bodies, size bounds, and errors naming the field.
#include "gateway/client/view/view_data.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/config/cell_file.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "common/status/status.h"
#include "gateway/client/plan_output.h"
#include "gateway/client/view/view_page.h"
#include "tests/unit/collision/test_util.h"

namespace cellplan::client::view {
namespace {

using nlohmann::json;
using kinematics::Joints;

config::CellFile DemoCell() { return config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml"); }
// The demo cell with the capsule preset UR5 (no link meshes of its own), for adding link meshes.
config::CellFile CapsuleDemoCell() {
  return config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/tests/data/cells/demo_capsules.yaml");
}

json Pose16(const Eigen::Isometry3d& p) {
  json a = json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.push_back(p.matrix()(r, c));
  return a;
}

// A rest-to-rest move a -> b over [t0, t0 + d]: smoothstep positions, its derivative as velocity,
// `n` points.
json Segment(const std::string& from, const std::string& to, const std::string& holding, const Joints& a,
             const Joints& b, double t0, double d, int n) {
  json pts = json::array();
  for (int i = 0; i < n; ++i) {
    const double s = double(i) / (n - 1), t = t0 + s * d;
    const double h = 3 * s * s - 2 * s * s * s, hd = (6 * s - 6 * s * s) / d;
    json q = json::array(), qd = json::array();
    for (int j = 0; j < 6; ++j) {
      q.push_back(a[j] + h * (b[j] - a[j]));
      qd.push_back(hd * (b[j] - a[j]));
    }
    pts.push_back({{"t", t}, {"q", q}, {"qd", qd}});
  }
  return {{"from", from}, {"to", to}, {"holding", holding.empty() ? json(nullptr) : json(holding)},
          {"planner", "direct"}, {"points", pts}, {"duration_s", d}};
}

class ViewDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cell_ = DemoCell();
    robot_ = kinematics::RobotFromProto(cell_.robot);
    start_ << 0, -1.57, 1.57, -1.57, -1.57, 0;
    grasp_ << -0.6, -1.2, 1.9, -2.3, -1.57, 0.2;
    put_ << 0.7, -1.3, 2.0, -2.3, -1.57, -0.1;
    plan_ = {{"format", "cellplan.plan/1"}, {"status", "PARTIAL"}};
    plan_["segments"] = json::array({Segment("start", "grasp:w1", "", start_, grasp_, 0.0, 1.2, 40),
                                     Segment("grasp:w1", "putaway:w1", "w1", grasp_, put_, 1.5, 1.7, 55),
                                     Segment("putaway:w1", "end", "", put_, start_, 3.5, 1.3, 30)});
    plan_["picks"] = json::array({{{"workpiece", "w1"},
                                   {"grasp_pose", Pose16(kinematics::ForwardKinematics(robot_, grasp_))},
                                   {"putaway_pose", Pose16(kinematics::ForwardKinematics(robot_, put_))}}});
    plan_["unreachable"] = json::array({{{"workpiece", "w2"}, {"reason", "no IK solution: out of reach"}}});
  }

  ViewData Build(const ViewOptions& o = {}) { return BuildViewData(plan_, cell_.robot, cell_.cell, nullptr, o); }

  config::CellFile cell_;
  kinematics::RobotModel robot_;
  Joints start_, grasp_, put_;
  json plan_;
};

TEST_F(ViewDataTest, SamplesCoverEverySegmentAtTheRateWithExactEnds) {
  const ViewData v = Build();
  ASSERT_EQ(v.segments.size(), 3u);
  const auto& s = v.samples;
  ASSERT_EQ(s.t.size(), s.q.size());
  ASSERT_EQ(s.t.size(), s.frames.size());
  for (size_t k = 0; k < v.segments.size(); ++k) {
    const ViewSegment& seg = v.segments[k];
    const json& pts = plan_["segments"][k]["points"];
    EXPECT_DOUBLE_EQ(seg.t0, pts.front()["t"].get<double>());
    EXPECT_DOUBLE_EQ(seg.t1, pts.back()["t"].get<double>());
    EXPECT_DOUBLE_EQ(s.t[seg.first_sample], seg.t0);
    EXPECT_DOUBLE_EQ(s.t[seg.first_sample + seg.sample_count - 1], seg.t1);
    for (int j = 0; j < 6; ++j) {
      EXPECT_DOUBLE_EQ(s.q[seg.first_sample][j], pts.front()["q"][j].get<double>());
      EXPECT_DOUBLE_EQ(s.q[seg.first_sample + seg.sample_count - 1][j], pts.back()["q"][j].get<double>());
    }
    for (int i = 1; i < seg.sample_count; ++i) {
      const double dt = s.t[seg.first_sample + i] - s.t[seg.first_sample + i - 1];
      EXPECT_GT(dt, 0);
      EXPECT_LE(dt, 1.0 / 30 * 1.26);  // the rate, the last step up to a quarter longer
    }
    EXPECT_GE(seg.sample_count, static_cast<int>((seg.t1 - seg.t0) * 30));
  }
  EXPECT_NEAR(v.segments[0].dwell_after_s, 0.3, 1e-12);
  EXPECT_NEAR(v.segments[1].dwell_after_s, 0.3, 1e-12);
  EXPECT_EQ(v.segments[2].dwell_after_s, 0);
  EXPECT_DOUBLE_EQ(v.doc["duration_s"].get<double>(), 4.8);
}

TEST_F(ViewDataTest, InteriorSamplesAreThePlansInterpolation) {
  const ViewData v = Build();
  const ViewSegment& seg = v.segments[1];
  const json& pts = plan_["segments"][1]["points"];
  for (int i = 1; i + 1 < seg.sample_count; ++i) {
    const double t = v.samples.t[seg.first_sample + i];
    size_t p = 0;
    while (p + 2 < pts.size() && pts[p + 1]["t"].get<double>() <= t) ++p;
    v1::TrajectoryPoint a, b;
    a.set_t(pts[p]["t"]);
    b.set_t(pts[p + 1]["t"]);
    for (int j = 0; j < 6; ++j) {
      a.add_q(pts[p]["q"][j]);
      a.add_qd(pts[p]["qd"][j]);
      b.add_q(pts[p + 1]["q"][j]);
      b.add_qd(pts[p + 1]["qd"][j]);
    }
    const auto q = InterpolateTrajectory(a, b, t);
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(v.samples.q[seg.first_sample + i][j], q[j], 1e-12);
  }
}

TEST_F(ViewDataTest, EmbeddedPosesAreTheCppForwardKinematics) {
  const ViewData v = Build();
  const json& d = v.doc["samples"];
  const auto t = Float32FromBase64(d["t"]);
  const auto q = Float32FromBase64(d["q"]);
  const auto poses = Float32FromBase64(d["poses"]);
  const size_t n = v.samples.t.size();
  ASSERT_EQ(d["count"].get<size_t>(), n);
  ASSERT_EQ(t.size(), n);
  ASSERT_EQ(q.size(), n * 6);
  ASSERT_EQ(poses.size(), n * kViewFrames * 7);
  for (size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(t[i], v.samples.t[i], 1e-5);
    Joints qi;
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR(q[i * 6 + j], v.samples.q[i][j], 1e-6);
      qi[j] = v.samples.q[i][j];
    }
    const auto frames = kinematics::LinkFrames(robot_, qi);
    for (int f = 0; f < kViewFrames; ++f) {
      const float* p = &poses[(i * kViewFrames + f) * 7];
      const Eigen::Vector3d pos(p[0], p[1], p[2]);
      const Eigen::Quaterniond rot(p[6], p[3], p[4], p[5]);
      EXPECT_LT((pos - frames[f].translation()).norm(), 1e-5) << "sample " << i << " frame " << f;
      EXPECT_LT(rot.angularDistance(Eigen::Quaterniond(frames[f].linear())), 1e-4) << "sample " << i << " frame " << f;
    }
  }
  // The TCP frame at the grasp is the plan's grasp pose.
  const auto& tcp = v.samples.frames[v.segments[0].first_sample + v.segments[0].sample_count - 1][kinematics::kTcpFrame];
  EXPECT_LT((tcp.translation() - kinematics::ForwardKinematics(robot_, grasp_).translation()).norm(), 1e-12);
}

TEST_F(ViewDataTest, WorkpiecesAreHeldWhileCarriedAndLeftAtTheTcp) {
  const ViewData v = Build();
  const json& wps = v.doc["workpieces"];
  ASSERT_EQ(wps.size(), 2u);
  const json& w1 = wps[0];
  EXPECT_EQ(w1["id"], "w1");
  EXPECT_EQ(w1["type"], "box");
  EXPECT_TRUE(w1["reachable"].get<bool>());
  ASSERT_EQ(w1["events"].size(), 2u);
  EXPECT_DOUBLE_EQ(w1["events"][0]["t"].get<double>(), 1.2);  // gripped on arrival, before the dwell
  EXPECT_TRUE(w1["events"][0]["held"].get<bool>());
  EXPECT_DOUBLE_EQ(w1["events"][1]["t"].get<double>(), 3.2);
  EXPECT_FALSE(w1["events"][1]["held"].get<bool>());
  const Eigen::Vector3d put = kinematics::ForwardKinematics(robot_, put_).translation();
  for (int r = 0; r < 3; ++r) EXPECT_NEAR(w1["events"][1]["pose"][r * 4 + 3].get<double>(), put[r], 1e-6);
  const json& w2 = wps[1];
  EXPECT_FALSE(w2["reachable"].get<bool>());
  EXPECT_EQ(w2["reason"], "no IK solution: out of reach");
  EXPECT_FALSE(w2.contains("pose"));  // no task given: where it lies is unknown

  // With the task, the unreachable piece is drawn where it lies.
  v1::Task task;
  auto* tw = task.add_workpieces();
  tw->set_id("w2");
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(2.5, 0, 0.04);
  kinematics::PoseToProto(far, tw->add_grasp_poses());
  const ViewData vt = BuildViewData(plan_, cell_.robot, cell_.cell, &task);
  ASSERT_TRUE(vt.doc["workpieces"][1].contains("pose"));
  EXPECT_NEAR(vt.doc["workpieces"][1]["pose"][3].get<double>(), 2.5, 1e-9);
}

TEST_F(ViewDataTest, KindsAreReadOrDerived) {
  plan_["segments"][2]["kind"] = "put_retreat";
  const ViewData v = Build();
  EXPECT_EQ(v.segments[0].kind, "to grasp");
  EXPECT_EQ(v.segments[1].kind, "carry");
  EXPECT_EQ(v.segments[2].kind, "put_retreat");  // a linear kind is kept as the plan names it
  plan_["segments"][1]["to"] = "grasp:w1";  // a put-back: the carry move had no path
  EXPECT_EQ(Build().segments[1].kind, "put-back");
  plan_["segments"][1]["kind"] = "transfer";  // plan.json /2: a transfer gets its role
  EXPECT_EQ(Build().segments[1].kind, "put-back");
  plan_["segments"][2]["kind"] = "transfer";
  EXPECT_EQ(Build().segments[2].kind, "home");
}

TEST_F(ViewDataTest, BodiesAreTheCollisionModelsInTheirFrames) {
  const ViewData v = Build();
  const json& bodies = v.doc["bodies"];
  std::vector<std::string> names;
  for (const auto& b : bodies) {
    names.push_back(b["name"]);
    EXPECT_GE(b["frame"].get<int>(), 0);
    EXPECT_LT(b["frame"].get<int>(), kViewFrames);
    ASSERT_FALSE(b["collision"].empty());
    EXPECT_EQ(b["collision"][0]["pose"].size(), 16u);
  }
  // The demo cell's real UR5: its URDF links, each drawn as its collision mesh.
  for (const char* n : {"base_link_inertia", "shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link",
                        "wrist_2_link", "wrist_3_link", "gripper.body", "gripper.finger_left",
                        "gripper.finger_right", "held:box"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
  for (const auto& b : bodies) {
    if (b["name"] == "upper_arm_link" || b["name"] == "base_link_inertia") {
      EXPECT_EQ(b["collision"][0]["kind"], "mesh") << b["name"];
    }
    // The fingers close when holding: 0.08 m apart open, 0.03 m closed (the demo gripper).
    if (b["name"] == "gripper.finger_left") {
      ASSERT_TRUE(b.contains("closed_pose"));
      EXPECT_GT(b["collision"][0]["pose"][7].get<double>(), b["closed_pose"][7].get<double>());
    }
  }
  EXPECT_FALSE(v.doc["has_visual_meshes"].get<bool>());
  ASSERT_EQ(v.doc["obstacles"].size(), 5u);
  EXPECT_EQ(v.doc["obstacles"][3]["name"], "post");
}

TEST_F(ViewDataTest, LongPlansStayWithinTheSampleBound) {
  // 81 segments of 2.5 s (a 40-workpiece plan's shape, slow): 202 s of motion.
  json segs = json::array();
  double t = 0;
  for (int k = 0; k < 81; ++k) {
    const Joints& a = k % 2 ? grasp_ : put_;
    const Joints& b = k % 2 ? put_ : grasp_;
    segs.push_back(Segment("putaway:w", "grasp:w", "", a, b, t, 2.5, 120));
    t += 2.8;
  }
  plan_["segments"] = segs;
  ViewOptions o;
  const ViewData v = Build(o);
  EXPECT_LE(v.samples.t.size(), static_cast<size_t>(o.max_samples));
  EXPECT_LT(v.doc.dump().size(), 6u * 1000 * 1000);  // ~240 B per sample of 8 frames, plus points
  o.max_samples = 1000;
  const ViewData small = Build(o);
  EXPECT_LE(small.samples.t.size(), 1000u);
  EXPECT_GE(small.samples.t.size(), 800u);
  EXPECT_LT(small.doc["samples"]["rate_hz"].get<double>(), 30);
}

TEST_F(ViewDataTest, AnEmptyPlanStillShowsTheCellAndWhyNothingIsPicked) {
  plan_["segments"] = json::array();
  plan_["picks"] = json::array();
  const ViewData v = Build();
  EXPECT_TRUE(v.segments.empty());
  EXPECT_TRUE(v.samples.t.empty());
  EXPECT_EQ(v.doc["samples"]["count"], 0);
  EXPECT_EQ(v.doc["duration_s"], 0.0);
  EXPECT_TRUE(v.doc["plan"].is_object());
  EXPECT_EQ(v.doc["obstacles"].size(), 5u);
  ASSERT_EQ(v.doc["workpieces"].size(), 1u);
  EXPECT_FALSE(v.doc["workpieces"][0]["reachable"].get<bool>());
}

TEST_F(ViewDataTest, BadPlansNameTheField) {
  auto expect_field = [&](const json& plan, const std::string& field) {
    try {
      BuildViewData(plan, cell_.robot, cell_.cell, nullptr);
      ADD_FAILURE() << "accepted a plan with a bad " << field;
    } catch (const StatusError& e) {
      EXPECT_EQ(e.status().field, field) << e.status().message;
      EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    }
  };
  json p = plan_;
  p["segments"][1]["points"][3]["q"] = json::array({1, 2, 3});
  expect_field(p, "segments[1].points[3].q");
  p = plan_;
  p["segments"][2]["points"][0]["t"] = 0.5;  // goes back in time
  expect_field(p, "segments[2].points[0].t");
  p = plan_;
  p["segments"][0].erase("to");
  expect_field(p, "segments[0].to");
  p = plan_;
  p["picks"][0]["grasp_pose"][0] = 7;  // not a rotation
  expect_field(p, "picks[0].grasp_pose");
  p = plan_;
  p.erase("segments");
  expect_field(p, "plan.segments");
}

TEST_F(ViewDataTest, MeshesAreEmbeddedOnceAndBounded) {
  const collision::TriangleMesh tet = collision::testing::Tetrahedron(0.2, 0.3);
  // The capsule preset on purpose: a robot with no meshes of its own gets one link mesh.
  const config::CellFile capsules = CapsuleDemoCell();
  v1::CellModel cell = capsules.cell;
  auto* o = cell.add_obstacles();
  o->set_name("scanner");
  o->mutable_shape()->mutable_mesh()->set_stl(collision::testing::BinaryStl(tet));
  v1::RobotModel robot = capsules.robot;
  auto* lm = robot.add_link_meshes();
  lm->set_link(3);
  lm->mutable_mesh()->set_stl(collision::testing::AsciiStl(tet));
  const ViewData v = BuildViewData(plan_, robot, cell, nullptr);
  const json& meshes = v.doc["meshes"];
  ASSERT_EQ(meshes.size(), 2u);  // the forearm's (the checker's and the visual one) and the scanner
  for (const auto& m : meshes) {
    EXPECT_EQ(m["triangles"].get<int>(), 4);
    const auto pos = Float32FromBase64(m["positions"]);
    const auto idx = Float32FromBase64(m["indices"]);
    EXPECT_EQ(pos.size(), 3 * m["vertices"].get<size_t>());
    ASSERT_EQ(idx.size(), 12u);
    for (float i : idx) EXPECT_LT(i, m["vertices"].get<float>());
    float zmax = 0;
    for (size_t k = 2; k < pos.size(); k += 3) zmax = std::max(zmax, pos[k]);
    EXPECT_NEAR(zmax, 0.3, 1e-6);
  }
  EXPECT_TRUE(v.doc["has_visual_meshes"].get<bool>());
  const json& scanner = v.doc["obstacles"].back();
  EXPECT_EQ(scanner["name"], "scanner");
  EXPECT_EQ(scanner["shapes"][0]["kind"], "mesh");
  for (const auto& b : v.doc["bodies"]) {
    if (b["name"] != "forearm") continue;
    EXPECT_EQ(b["frame"], 3);
    EXPECT_EQ(b["collision"][0]["kind"], "mesh");
    EXPECT_EQ(b["visual"], b["collision"]);
  }
  ViewOptions o2;
  o2.max_mesh_triangles = 6;
  try {
    BuildViewData(plan_, robot, cell, nullptr, o2);
    ADD_FAILURE() << "8 triangles passed a bound of 6";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "cell.obstacles[5]") << e.status().message;
  }
}

TEST_F(ViewDataTest, PageInlinesEverythingAndKeepsDataInsideItsScript) {
  v1::CellModel cell = cell_.cell;
  cell.mutable_obstacles(4)->set_name("</script><b>mast</b>");  // not in an allowed pair
  const ViewData v = BuildViewData(plan_, cell_.robot, cell, nullptr);
  const std::string page = RenderViewPage(v.doc);
  EXPECT_EQ(page.find("/*@"), std::string::npos);  // every marker filled
  EXPECT_NE(page.find("OrbitControls"), std::string::npos);
  EXPECT_NE(page.find("WebGLRenderer"), std::string::npos);
  EXPECT_EQ(page.find("</script><b>"), std::string::npos);
  // Nothing is loaded from elsewhere: no external scripts, styles or images.
  for (const char* ref : {"src=\"http", "href=\"http", "src=\"//", "import("}) {
    EXPECT_EQ(page.find(ref), std::string::npos) << ref;
  }
  const std::string open = "<script type=\"application/json\" id=\"view-data\">";
  const size_t a = page.find(open), b = page.find("</script>", a);
  ASSERT_NE(a, std::string::npos);
  const json back = json::parse(page.substr(a + open.size(), b - a - open.size()));
  EXPECT_EQ(back["obstacles"][4]["name"], "</script><b>mast</b>");
  EXPECT_EQ(back["segments"].size(), 3u);
}

}  // namespace
}  // namespace cellplan::client::view
