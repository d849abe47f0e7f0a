// The pinned covering spheres (deploy/robots/ur*_spheres.yaml) cover the meshes they were fitted
// to, the spheres checker is conservative against the exact meshes in the demo cell, the exact mode
// gives the exact verdict, and the wire spheres are validated with errors naming the field.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <random>

#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/config/sphere_file.h"
#include "common/kinematics/robot_proto.h"
#include "common/collision/sphere_fit.h"
#include "common/limits/count_limits.h"
#include "common/status/status.h"
#include "tests/support/ur_robots.h"

namespace cellplan::collision {
namespace {

using kinematics::Joints;

const std::string kDemo = std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/";

class PinnedSpheres : public ::testing::TestWithParam<const char*> {};

TEST_P(PinnedSpheres, CoverEveryVertexAndTwoMillimetreSamplesOfEveryLinkMesh) {
  const std::string model = GetParam();
  v1::RobotModel robot = testing::LoadUrRobot(model);
  config::ApplySphereFile(testing::RobotsDir() + "/" + model + "_spheres.yaml", "robot.spheres", &robot);
  const RobotGeometry g = RobotGeometryFromProto(robot, "robot");
  ASSERT_EQ(g.links.size(), 7u);
  for (const RobotLink& link : g.links) {
    ASSERT_EQ(link.shapes.size(), 1u);
    const LinkShape& shape = link.shapes[0];
    const SphereSet& s = shape.spheres;
    ASSERT_GT(s.size(), 0) << link.name;
    std::vector<Eigen::Vector3d> points = SampleSurface(shape.shape.mesh, 0.002);
    points.insert(points.end(), shape.shape.mesh.vertices.begin(), shape.shape.mesh.vertices.end());
    int missed = 0;
    for (const Eigen::Vector3d& p : points) {
      bool in = false;
      for (int k = 0; k < s.size() && !in; ++k) {
        in = (p - Eigen::Vector3d(s.cx[k], s.cy[k], s.cz[k])).norm() <= s.r[k];
      }
      missed += in ? 0 : 1;
    }
    EXPECT_EQ(missed, 0) << model << " " << link.name << " of " << points.size();
  }
}
INSTANTIATE_TEST_SUITE_P(Ur, PinnedSpheres, ::testing::Values("ur5", "ur10"));

std::vector<Joints> RandomConfigs(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  std::vector<Joints> qs(n);
  for (auto& q : qs) {
    for (int j = 0; j < 6; ++j) q[j] = u(rng);
  }
  return qs;
}

// The real-UR5 demo cell with its spheres stripped: the exact meshes alone.
config::CellFile ExactMeshes(config::CellFile f) {
  for (auto& link : *f.robot.mutable_links()) {
    for (auto& shape : *link.mutable_collision()) shape.clear_spheres();
  }
  return f;
}

TEST(PinnedSpheres, SpheresNeverCallFreeWhatTheExactMeshesFindColliding) {
  const config::CellFile spheres = config::LoadCellFile(kDemo + "cell.yaml");
  ASSERT_GT(spheres.robot.links(0).collision(0).spheres_size(), 0);
  config::CellFile confirm = spheres;
  confirm.robot.set_collision_check(v1::COLLISION_CHECK_EXACT);
  const config::CellFile exact = ExactMeshes(spheres);
  const auto ms = CollisionModelFromProto(spheres.robot, spheres.cell);
  const auto mc = CollisionModelFromProto(confirm.robot, confirm.cell);
  const auto me = CollisionModelFromProto(exact.robot, exact.cell);
  int exact_hits = 0, sphere_only = 0;
  for (const char* holding : {"", "box"}) {
    for (const Joints& q : RandomConfigs(500, 5)) {
      const CollisionResult e = me->Check(q, holding), s = ms->Check(q, holding), c = mc->Check(q, holding);
      if (e.in_collision) {
        ++exact_hits;
        EXPECT_TRUE(s.in_collision) << "spheres call free what the meshes find colliding: " << e.body_a << "/"
                                    << e.body_b;
      } else {
        sphere_only += s.in_collision;
      }
      EXPECT_EQ(c.in_collision, e.in_collision) << "the exact mode must give the exact verdict";
    }
  }
  EXPECT_GT(exact_hits, 100);  // both verdicts occur
  EXPECT_LT(exact_hits, 900);
  RecordProperty("sphere_only_collisions", sphere_only);
}

TEST(PinnedSpheres, DemoStartIsFreeAndTheTableIsHitWithTheLinkNamed) {
  config::CellFile f = config::LoadCellFile(kDemo + "cell.yaml");
  const auto m = CollisionModelFromProto(f.robot, f.cell);
  f.robot.set_collision_check(v1::COLLISION_CHECK_EXACT);
  const auto exact = CollisionModelFromProto(f.robot, f.cell);
  const Joints start = (Joints() << M_PI / 2, -M_PI / 2, M_PI / 2, -M_PI / 2, -M_PI / 2, 0).finished();
  const CollisionResult free = m->Check(start);
  EXPECT_FALSE(free.in_collision) << free.body_a << "/" << free.body_b;
  const Joints down = (Joints() << 0, -0.3, 1.9, 0, M_PI / 2, 0).finished();
  // The spheres find a collision (their first: the upper arm's spheres against a link's); the exact
  // meshes name the table.
  const CollisionResult r = m->Check(down);
  ASSERT_TRUE(r.in_collision);
  EXPECT_FALSE(r.body_a.empty());
  EXPECT_FALSE(r.body_b.empty());
  const CollisionResult e = exact->Check(down);
  ASSERT_TRUE(e.in_collision);
  EXPECT_EQ(e.body_b, "table");
  // The batch: the first colliding configuration is found and named.
  CollisionResult hit;
  const std::vector<Joints> batch = {start, start, down, start};
  EXPECT_EQ(exact->FirstCollision(batch, "", &hit), 2);
  EXPECT_EQ(hit.body_b, "table");
  EXPECT_EQ(m->FirstCollision(batch), 2);
  EXPECT_EQ(m->FirstCollision(std::vector<Joints>{start, start}), -1);
}

// A one-link robot message with a small mesh, for the wire validation.
v1::RobotModel WithSpheres(const std::vector<std::array<double, 4>>& spheres) {
  v1::RobotModel robot = testing::LoadUrRobot("ur5");
  auto* shape = robot.mutable_links(3)->mutable_collision(0);
  for (const auto& s : spheres) {
    auto* c = shape->add_spheres();
    c->set_x(s[0]);
    c->set_y(s[1]);
    c->set_z(s[2]);
    c->set_radius(s[3]);
  }
  return robot;
}

void ExpectField(const v1::RobotModel& robot, const std::string& field, const std::string& why) {
  try {
    RobotGeometryFromProto(robot, "robot");
    ADD_FAILURE() << "accepted; expected an error at " << field;
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field, field) << e.what();
    EXPECT_NE(e.status().message.find(why), std::string::npos) << e.what();
  }
}

TEST(PinnedSpheres, WireSpheresAreValidatedWithTheFieldNamed) {
  const std::string f = "robot.links[3].collision[0].spheres";
  EXPECT_NO_THROW(RobotGeometryFromProto(WithSpheres({{0, 0, 0, 0.05}}), "robot"));
  ExpectField(WithSpheres({{0, 0, 0, 0.05}, {NAN, 0, 0, 0.05}}), f + "[1]", "finite");
  ExpectField(WithSpheres({{0, 0, 0, 0}}), f + "[0].radius", "> 0");
  ExpectField(WithSpheres({{0, 0, 0, -1}}), f + "[0].radius", "> 0");
  ExpectField(WithSpheres({{0, 0, 0, INFINITY}}), f + "[0].radius", "finite");
  std::vector<std::array<double, 4>> many(limits::kMaxCoveringSpheresPerShape + 1, {0, 0, 0, 0.01});
  ExpectField(WithSpheres(many), f, "above the maximum");
  v1::RobotModel unknown = WithSpheres({});
  unknown.set_collision_check(static_cast<v1::CollisionCheck>(7));
  ExpectField(unknown, "robot.collision_check", "unknown value 7");
  // Spheres on a primitive are refused, not ignored.
  v1::RobotModel box = WithSpheres({});
  auto* shape = box.mutable_links(3)->mutable_collision(0);
  shape->mutable_shape()->mutable_box()->set_x(0.1);
  shape->mutable_shape()->mutable_box()->set_y(0.1);
  shape->mutable_shape()->mutable_box()->set_z(0.1);
  shape->add_spheres()->set_radius(0.1);
  ExpectField(box, f, "mesh shapes");
}

}  // namespace
}  // namespace cellplan::collision

namespace cellplan::collision {
namespace {

// Pair by pair, on random configurations and on configurations within 1e-3 rad of a collision
// boundary (bisected between a colliding and a free one): where the exact meshes (FCL, no spheres)
// find a pair colliding, the default checker does too, for the cell's pairs and the robot's own.
// Robot-robot pairs are confirmed on the exact pair, so of the configurations the meshes find free
// only the cell's pairs (15 mm padding) may call a few colliding (measured: 1.0 %,
// tests/bench/collision/sphere_accuracy; 91-99 % before the confirmation).
TEST(PinnedSpheres, NoFalseFreeAndFewFalseCollisionsPairByPair) {
  const config::CellFile spheres = config::LoadCellFile(kDemo + "cell.yaml");
  const config::CellFile exact = ExactMeshes(spheres);
  const auto ms = CollisionModelFromProto(spheres.robot, spheres.cell);
  const auto me = CollisionModelFromProto(exact.robot, exact.cell);
  std::vector<Joints> qs = RandomConfigs(300, 11);
  // Near the boundary: bisect between consecutive random configurations of different verdicts.
  const std::vector<Joints> base = RandomConfigs(400, 12);
  int near = 0;
  for (size_t k = 0; k + 1 < base.size() && near < 60; ++k) {
    Joints lo = base[k], hi = base[k + 1];
    if (me->IsFree(lo) == me->IsFree(hi)) continue;
    const bool lo_free = me->IsFree(lo);
    for (int it = 0; it < 12; ++it) {
      const Joints mid = (lo + hi) / 2;
      (me->IsFree(mid) == lo_free ? lo : hi) = mid;
    }
    qs.push_back(lo);
    qs.push_back(hi);
    ++near;
  }
  ASSERT_GE(near, 30);
  int exact_free = 0, called = 0, self_hits = 0, env_hits = 0;
  for (const char* holding : {"", "box"}) {
    for (size_t k = 0; k < qs.size(); ++k) {
      const Joints& q = qs[k];
      const bool random = k < 300;  // the rest sit on a boundary, where padding must say colliding
      const auto vs = ms->CheckEveryPair(q, holding), ve = me->CheckEveryPair(q, holding);
      ASSERT_EQ(vs.size(), ve.size());
      bool any_e = false, any_s = false;
      for (size_t p = 0; p < vs.size(); ++p) {
        ASSERT_EQ(vs[p].a + vs[p].b, ve[p].a + ve[p].b);
        if (ve[p].in_collision) {
          (ve[p].self ? self_hits : env_hits) += 1;
          EXPECT_TRUE(vs[p].in_collision) << "false free: " << vs[p].a << "/" << vs[p].b << " holding '" << holding
                                          << "' at " << q.transpose();
        }
        // A robot pair is decided exactly: the same verdict.
        if (vs[p].self) {
          EXPECT_EQ(vs[p].in_collision, ve[p].in_collision) << vs[p].a << "/" << vs[p].b << " at " << q.transpose();
        }
        any_e = any_e || ve[p].in_collision;
        any_s = any_s || vs[p].in_collision;
      }
      EXPECT_EQ(ms->Check(q, holding).in_collision, any_s);
      if (!any_e && random) {
        ++exact_free;
        called += any_s;
      }
    }
  }
  EXPECT_GT(self_hits, 50);  // both kinds of pair collide in the sample
  EXPECT_GT(env_hits, 50);
  ASSERT_GT(exact_free, 80);
  EXPECT_LT(called, exact_free / 10) << called << " of " << exact_free << " exact-free configurations called colliding";
}

// The spheres' verdict leaves free space, and the pairs that collide are listed (diagnosis).
TEST(PinnedSpheres, SpheresLeaveFreeConfigurations) {
  const config::CellFile f = config::LoadCellFile(kDemo + "cell.yaml");
  const auto m = CollisionModelFromProto(f.robot, f.cell);
  std::map<std::string, int> pairs;
  int free = 0;
  for (const Joints& q : RandomConfigs(400, 9)) {
    const CollisionResult r = m->Check(q);
    if (!r.in_collision) ++free;
    else ++pairs[r.body_a + "/" + r.body_b];
  }
  std::string hist;
  for (const auto& [p, n] : pairs) hist += p + ": " + std::to_string(n) + "\n";
  EXPECT_GT(free, 0) << hist;
  RecordProperty("pairs", hist);
  std::printf("%s", hist.c_str());
}

}  // namespace
}  // namespace cellplan::collision
