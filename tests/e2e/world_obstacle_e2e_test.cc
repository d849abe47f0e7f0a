// Issue #15, placed pieces and the fixture as obstacles of the free moves, through the real
// launcher, services and client. Each test first shows, with the independent world re-check (the
// planner's QueryWorld, half the safety margin), that the straight joint move the plan would make
// without the world collides, then that the plan is OK and every segment is free in its world.
// The tasks keep their linear moves short (1 cm), so that the free moves run low, at the height
// of the placed pieces and just above the fixture.
// The scenarios were built on the capsule UR5 and run in the capsule demo cell
// (tests/data/cells/demo_capsules.yaml): on the demo cell's real UR5 the same straight carries also
// hit the post (forearm_link, wrist_1_link: the joint housings the capsules miss, issue 12), so the
// placed piece or the fixture would no longer be the only reason to leave the straight move.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/kinematics/robot_proto.h"
#include "services/path/lib/query_world.h"
#include "tests/e2e/cluster.h"
#include "tests/e2e/plan_checks.h"
#include "tests/e2e/segment_world.h"

namespace cellplan::e2e {
namespace {

using kinematics::Joints;
using nlohmann::json;

// The capsule demo cell (see the top).
std::string CapsuleCell() { return SourceDir() + "/tests/data/cells/demo_capsules.yaml"; }

constexpr double kLinear = 0.01;  // m, the tasks' approach and retreat
constexpr double kGraspZ = 0.04, kPutZ = 0.06;  // TCP on the tray / in a fixture slot

// A workpiece: its grasp on the tray (x, y, yaw) and its fixture slot (x, y).
struct Wp {
  std::string id;
  double gx, gy, gyaw, px, py;
};

// Tool down (Rz(yaw) * Rx(pi)), row-major 4 x 4.
std::vector<double> ToolDown(double x, double y, double z, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c, s, 0, x, s, -c, 0, y, 0, 0, -1, z, 0, 0, 0, 1};
}

std::string List(const std::vector<double>& v) {
  std::string out = "[";
  for (size_t k = 0; k < v.size(); ++k) out += (k ? ", " : "") + std::to_string(v[k]);
  return out + "]";
}

const std::vector<double> kHome{M_PI / 2, -M_PI / 2, M_PI / 2, -M_PI / 2, -M_PI / 2, 0};

std::string YamlTask(const std::vector<Wp>& wps, double approach = kLinear) {
  std::string out = "start: " + List(kHome) + "\nend: " + List(kHome) + "\napproach: " +
                    std::to_string(approach) + "\nretreat: " + std::to_string(kLinear) +
                    "\nworkpieces:\n";
  for (const Wp& w : wps) {
    out += "  - id: " + w.id + "\n    grasp_poses:\n      - " + List(ToolDown(w.gx, w.gy, kGraspZ, w.gyaw)) +
           "\n    putaway_poses:\n      - " + List(ToolDown(w.px, w.py, kPutZ, 0)) + "\n";
  }
  return out;
}

PlanExpectations Expect(const std::vector<Wp>& wps) {
  PlanExpectations e;
  e.start = e.end = kHome;
  for (const Wp& w : wps) {
    e.workpiece_ids.push_back(w.id);
    e.grasp_poses[w.id] = {ToolDown(w.gx, w.gy, kGraspZ, w.gyaw)};
    e.putaway_poses[w.id] = {ToolDown(w.px, w.py, kPutZ, 0)};
  }
  e.cell_file = CapsuleCell();
  return e;
}

// The demo cell's collision model at half its safety margin, as the world re-check holds plans
// to (world_recheck.h): a collision found with it is a collision with room to spare.
std::unique_ptr<collision::CollisionModel> RecheckModel() {
  config::CellFile file = config::LoadCellFile(CapsuleCell());
  const double margin = collision::CollisionModelFromProto(file.robot, file.cell)->cell().safety_margin;
  file.cell.set_no_safety_margin(false);
  file.cell.set_safety_margin(margin / 2);
  return collision::CollisionModelFromProto(file.robot, file.cell);
}

v1::PresentWorkpiece Present(const std::string& id, const std::vector<double>& pose) {
  v1::PresentWorkpiece w;
  w.set_id(id);
  w.set_type("box");  // the demo cell's type; its grasp offset is the identity
  for (double m : pose) w.mutable_pose()->add_m(m);
  return w;
}

// Every collision ("body_a touches body_b") of the straight joint move a -> b in `spec`'s world,
// at 0.5 deg steps.
std::set<std::string> StraightMoveHits(const collision::CollisionModel& model,
                                       const v1::SegmentSpec& spec, const Joints& a, const Joints& b) {
  const path::QueryWorld world(model, spec, a, b, "segment");
  std::set<std::string> hits;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / (0.5 * M_PI / 180))));
  for (int i = 0; i <= n; ++i) {
    const path::StateCheck c = world.Check(a + (b - a) * (static_cast<double>(i) / n));
    if (!c.valid) hits.insert(c.body_a + " touches " + c.body_b);
  }
  return hits;
}

// The hits of the straight carry (holding a box) between the ends of the plan's segment `carry`,
// with `present` the pieces in the world then.
std::set<std::string> StraightCarryHits(const json& carry, const std::vector<v1::PresentWorkpiece>& present) {
  v1::SegmentSpec spec;
  spec.set_holding("box");
  for (const auto& w : present) *spec.add_present() = w;
  return StraightMoveHits(*RecheckModel(), spec, PointQ(carry.at("points").front()),
                          PointQ(carry.at("points").back()));
}

std::string Join(const std::set<std::string>& s) {
  std::string out;
  for (const auto& x : s) out += (out.empty() ? "" : "; ") + x;
  return out.empty() ? "(none)" : out;
}

// The plan's segment of `kind` from `from` to `to`, or null.
const json* FindSegment(const json& plan, const std::string& kind, const std::string& from,
                        const std::string& to) {
  for (const json& s : plan.at("segments")) {
    if (s.value("kind", std::string("transfer")) == kind && s.at("from") == from && s.at("to") == to)
      return &s;
  }
  return nullptr;
}

std::vector<double> PutawayPose(const json& plan, const std::string& id) {
  for (const json& p : plan.at("picks"))
    if (p.at("workpiece") == id) return p.at("putaway_pose").get<std::vector<double>>();
  ADD_FAILURE() << id << " is not among the picks";
  return ToolDown(0, 0, 0, 0);
}

class WorldObstacleE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(cluster_.started()) << cluster_.launch_log();
    ASSERT_TRUE(cluster_.WaitRoadmapsBuilt(std::chrono::minutes(3), CapsuleCell()));
    dir_ = MakeTempDir("cellplan-world-obstacle");
  }

  RunResult PlanTask(const std::string& yaml, json* plan) {
    const std::string task = dir_ + "/task.yaml", out = dir_ + "/plan.json";
    WriteFile(task, yaml);
    const RunResult r = cluster_.Client({"plan", "--cell", CapsuleCell(),
                                         "--task", task, "--out", out, "--deadline-ms", "60000"},
                                        std::chrono::seconds(90));
    const std::string body = ReadFile(out);
    if (!body.empty()) *plan = json::parse(body);
    return r;
  }

  Cluster cluster_;
  std::string dir_;
};

// Near the base (the swings clear the post): wp0 goes to the fixture's front slot (0.28, 0.199),
// wp1 to the slot diagonally behind it: carrying wp1 there straight (a low swing about the base)
// passes through wp0 once wp0 is placed. The plan goes around wp0 or puts wp1 down first.
TEST_F(WorldObstacleE2E, AStraightMoveThroughAPlacedPieceIsGoneAroundOrAvoidedByTheOrder) {
  const std::vector<Wp> wps{{"wp0", 0.30, -0.30, 0, 0.28, 0.19875},
                            {"wp1", 0.20, -0.15, 0, 0.22, 0.25625}};
  json plan;
  const RunResult r = PlanTask(YamlTask(wps), &plan);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  ASSERT_EQ(plan.at("status"), "OK");
  ASSERT_EQ(plan.at("picks").size(), 2u);
  const json* carry = FindSegment(plan, "transfer", "grasp:wp1", "putaway:wp1");
  ASSERT_NE(carry, nullptr);
  // The straight carry of wp1 between the ends the plan chose, with wp0 placed.
  const std::set<std::string> hits = StraightCarryHits(*carry, {Present("wp0", PutawayPose(plan, "wp0"))});
  // It hits wp0 and nothing else: without wp0 in the world it would be the plan's carry.
  ASSERT_FALSE(hits.empty()) << "the straight carry does not reach wp0";
  for (const std::string& h : hits) EXPECT_NE(h.find("touches workpiece:wp0"), std::string::npos) << h;
  const auto order = plan.at("order").get<std::vector<std::string>>();
  std::printf("order %s, %s; the straight carry of wp1 hits: %s\n", order.at(0).c_str(),
              order.at(1).c_str(), Join(hits).c_str());
  // Every segment free in its world (wp0 placed, if it was, during the carry of wp1).
  for (const auto& p : CheckPlan(plan, Expect(wps))) ADD_FAILURE() << p;
}

// A carry from the tray into a slot in the fixture's second half, the put approach off (the
// carry ends at the put-down, where the piece may touch the fixture only within kTransferRestZone,
// query_world.h): straight and low, the held piece would be dragged across the fixture. The
// plan's carry is not that move.
TEST_F(WorldObstacleE2E, ACarryDraggingTheHeldPieceThroughTheFixtureIsRejected) {
  const std::vector<Wp> wps{{"wp0", 0.20, -0.15, 0, 0.22, 0.37125}};
  json plan;
  const RunResult r = PlanTask(YamlTask(wps, 0), &plan);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  ASSERT_EQ(plan.at("status"), "OK");
  const json* carry = FindSegment(plan, "transfer", "grasp:wp0", "putaway:wp0");
  ASSERT_NE(carry, nullptr);
  const std::set<std::string> hits = StraightCarryHits(*carry, {});
  std::printf("the straight carry hits: %s; planned by %s\n", Join(hits).c_str(),
              carry->value("planner", std::string("?")).c_str());
  // Only the held piece, only the fixture: with the held piece allowed to touch the fixture
  // everywhere (before issue #15) it would be the plan's carry.
  EXPECT_EQ(hits, std::set<std::string>{"held:box touches fixture"}) << Join(hits);
  EXPECT_NE(carry->value("planner", std::string()), "direct");
  for (const auto& p : CheckPlan(plan, Expect(wps))) ADD_FAILURE() << p;
}

}  // namespace
}  // namespace cellplan::e2e
