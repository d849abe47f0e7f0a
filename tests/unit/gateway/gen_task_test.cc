#include "gateway/client/gen_task.h"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <set>

#include "common/status/status.h"
#include "gateway/client/task_file.h"

namespace cellplan::client {
namespace {

TEST(GenTask, DeterministicPerSeedAndDifferentAcrossSeeds) {
  auto a = GenerateDemoTask({10, 7});
  auto b = GenerateDemoTask({10, 7});
  auto c = GenerateDemoTask({10, 8});
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());
  EXPECT_NE(a.SerializeAsString(), c.SerializeAsString());
}

TEST(GenTask, WorkpiecesLieOnTheTrayApartAndGoToDistinctSlots) {
  for (int n : {1, 10, 25, 40}) {
    for (uint64_t seed : {1, 2, 3}) {
      auto t = GenerateDemoTask({n, seed});
      ASSERT_EQ(t.workpieces_size(), n);
      EXPECT_NEAR(t.start().q(0), M_PI / 2, 1e-12);
      EXPECT_EQ(t.start().SerializeAsString(), t.end().SerializeAsString());
      std::set<std::pair<long, long>> slots;
      for (int i = 0; i < n; ++i) {
        const auto& w = t.workpieces(i);
        EXPECT_EQ(w.symmetry(), 2u);
        const auto& g = w.grasp_poses(0).m();
        EXPECT_NEAR(g[10], -1, 1e-12);  // tool z down
        EXPECT_NEAR(g[11], 0.04, 1e-12);
        // Footprint corners inside the tray (0.48 x 0.41 centred (0.38, -0.30)).
        for (double sx : {-0.025, 0.025})
          for (double sy : {-0.015, 0.015}) {
            double x = g[3] + g[0] * sx + g[1] * sy, y = g[7] + g[4] * sx + g[5] * sy;
            EXPECT_GT(x, 0.14);
            EXPECT_LT(x, 0.62);
            EXPECT_GT(y, -0.505);
            EXPECT_LT(y, -0.095);
          }
        const auto& p = w.putaway_poses(0).m();
        EXPECT_NEAR(p[11], 0.06, 1e-12);
        EXPECT_NEAR(p[10], -1, 1e-12);
        // Slots with clearance (issue #15): pitch 0.06 along x, 0.0575 across.
        long ix = std::lround((p[3] - 0.22) / 0.06), iy = std::lround((p[7] - 0.19875) / 0.0575);
        EXPECT_NEAR(p[3], 0.22 + 0.06 * ix, 1e-12);
        EXPECT_NEAR(p[7], 0.19875 + 0.0575 * iy, 1e-12);
        EXPECT_GE(ix, 0);
        EXPECT_LE(ix, 4);
        EXPECT_GE(iy, 0);
        EXPECT_LE(iy, 7);
        EXPECT_TRUE(slots.insert({ix, iy}).second) << "slot used twice";
        // Workpieces far enough apart that their boxes cannot overlap at any yaw... or, when
        // closer, still separated: check with the separating axis test on the footprints.
        for (int j = 0; j < i; ++j) {
          const auto& h = t.workpieces(j).grasp_poses(0).m();
          Eigen::Vector2d ca(g[3], g[7]), cb(h[3], h[7]);
          Eigen::Vector2d axes[4] = {{g[0], g[4]}, {g[1], g[5]}, {h[0], h[4]}, {h[1], h[5]}};
          bool separated = false;
          for (const auto& ax : axes) {
            auto radius = [&](const auto& m) {
              return 0.025 * std::abs(ax.dot(Eigen::Vector2d(m[0], m[4]))) +
                     0.015 * std::abs(ax.dot(Eigen::Vector2d(m[1], m[5])));
            };
            if (std::abs(ax.dot(ca - cb)) > radius(g) + radius(h)) separated = true;
          }
          EXPECT_TRUE(separated) << "workpieces " << i << " and " << j << " overlap, n=" << n;
        }
      }
    }
  }
}

// Issue #15: the other pieces are obstacles, so the fingers at the demo gripper's release width
// (0.05: fingers 0.01 thick, 0.0225 wide, centred 0.03 either side along the tool y axis) must
// clear every neighbouring box by more than the cell's 0.005 m safety margin. A gap along one
// separating axis is a lower bound on the distance.
TEST(GenTask, ReleasedFingersClearEveryNeighbour) {
  struct Rect {
    Eigen::Vector2d c, u, v;  // centre, unit axes
    double a, b;              // half sizes along u, v
  };
  const auto gap = [](const Rect& p, const Rect& q) {
    double best = -1;
    for (const Eigen::Vector2d& ax : {p.u, p.v, q.u, q.v}) {
      const double rp = p.a * std::abs(ax.dot(p.u)) + p.b * std::abs(ax.dot(p.v));
      const double rq = q.a * std::abs(ax.dot(q.u)) + q.b * std::abs(ax.dot(q.v));
      best = std::max(best, std::abs(ax.dot(p.c - q.c)) - rp - rq);
    }
    return best;
  };
  for (uint64_t seed : {1, 2, 3, 4}) {
    const auto t = GenerateDemoTask({40, seed});
    std::vector<Rect> boxes, fingers;
    for (const auto& w : t.workpieces()) {
      const auto& m = w.grasp_poses(0).m();
      const Eigen::Vector2d c(m[3], m[7]), u(m[0], m[4]), v(m[1], m[5]);
      boxes.push_back({c, u, v, 0.025, 0.015});
      for (double side : {-0.03, 0.03}) fingers.push_back({c + side * v, u, v, 0.01125, 0.005});
    }
    for (size_t i = 0; i < boxes.size(); ++i)
      for (size_t f = 0; f < fingers.size(); ++f) {
        if (f / 2 == i) continue;
        EXPECT_GT(gap(fingers[f], boxes[i]), 0.005)
            << "seed " << seed << ": a finger of wp" << f / 2 << " near wp" << i;
      }
  }
}

// Issue #15: the random layout puts pieces anywhere on the tray, still apart (separating axis
// with the 6 mm gap) and inside it, and dense enough that neighbours come closer than the open
// fingers' reach (8 cm opening): some pair nearer than 6.5 cm centre to centre.
TEST(GenTask, RandomLayoutKeepsPiecesApartOnTheTrayButClose) {
  for (int n : {10, kMaxRandomLayout}) {
    for (uint64_t seed : {1, 2, 3}) {
      const auto t = GenerateDemoTask({n, seed, TrayLayout::kRandom});
      ASSERT_EQ(t.workpieces_size(), n);
      EXPECT_NE(t.SerializeAsString(), GenerateDemoTask({n, seed}).SerializeAsString());
      double nearest = 1;
      for (int i = 0; i < n; ++i) {
        const auto& g = t.workpieces(i).grasp_poses(0).m();
        EXPECT_NEAR(g[10], -1, 1e-12);
        for (double sx : {-0.025, 0.025})
          for (double sy : {-0.015, 0.015}) {
            const double x = g[3] + g[0] * sx + g[1] * sy, y = g[7] + g[4] * sx + g[5] * sy;
            // The demo tray (0.48 x 0.41 at (0.38, -0.30)) less its 0.01 rim margin.
            EXPECT_GT(x, 0.15);
            EXPECT_LT(x, 0.61);
            EXPECT_GT(y, -0.495);
            EXPECT_LT(y, -0.105);
          }
        for (int j = 0; j < i; ++j) {
          const auto& h = t.workpieces(j).grasp_poses(0).m();
          const Eigen::Vector2d ca(g[3], g[7]), cb(h[3], h[7]);
          nearest = std::min(nearest, (ca - cb).norm());
          const Eigen::Vector2d axes[4] = {{g[0], g[4]}, {g[1], g[5]}, {h[0], h[4]}, {h[1], h[5]}};
          bool separated = false;
          for (const auto& ax : axes) {
            const auto radius = [&](const auto& m) {
              return 0.025 * std::abs(ax.dot(Eigen::Vector2d(m[0], m[4]))) +
                     0.015 * std::abs(ax.dot(Eigen::Vector2d(m[1], m[5])));
            };
            separated |= std::abs(ax.dot(ca - cb)) > radius(g) + radius(h) + 0.005;
          }
          EXPECT_TRUE(separated) << "workpieces " << i << " and " << j << " too close, n=" << n;
        }
      }
      if (n == kMaxRandomLayout) EXPECT_LT(nearest, 0.065) << "seed " << seed;
    }
  }
  try {
    GenerateDemoTask({kMaxRandomLayout + 1, 1, TrayLayout::kRandom});
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "workpieces");
  }
}

TEST(GenTask, MoreThanFortyIsAnError) {
  try {
    GenerateDemoTask({41, 1});
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "workpieces");
  }
}

TEST(GenTask, YamlAndTextRoundTrip) {
  auto t = GenerateDemoTask({6, 11});
  TaskContext ctx;
  ctx.default_type = "box";
  auto y = ParseTaskYaml(TaskToYaml(t), "gen.yaml", ctx);
  ASSERT_EQ(y.workpieces_size(), 6);
  auto x = ParseTaskText(TaskToText(t), "gen.txt", ctx);
  ASSERT_EQ(x.workpieces_size(), 6);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(y.workpieces(i).id(), t.workpieces(i).id());
    EXPECT_EQ(y.workpieces(i).symmetry(), 2u);
    EXPECT_EQ(x.workpieces(i).symmetry(), 1u);  // the text format has none
    for (int k = 0; k < 16; ++k) {
      EXPECT_NEAR(y.workpieces(i).grasp_poses(0).m(k), t.workpieces(i).grasp_poses(0).m(k), 1e-11);
      EXPECT_NEAR(x.workpieces(i).putaway_poses(0).m(k), t.workpieces(i).putaway_poses(0).m(k), 1e-11);
    }
  }
  EXPECT_EQ(ParseTaskYaml(TaskToYaml(GenerateDemoTask({0, 1})), "e.yaml", ctx).workpieces_size(), 0);
}

}  // namespace
}  // namespace cellplan::client
