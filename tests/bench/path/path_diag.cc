// Diagnostics of the demo cell's free space (not a benchmark): for uniformly random collision-free
// configurations, how many small perturbations are free, and which body pairs block.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <map>
#include <numeric>
#include <random>

#include "common/collision/collision_model.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"
#include "services/path/lib/rrt_connect.h"
#include "tests/unit/path/demo_util.h"

using namespace cellplan;

// Union-find over a k-NN graph whose edges are checked at 1 deg: the connected components of the
// free space as far as this graph sees them.
struct Dsu {
  std::vector<int> p;
  explicit Dsu(int n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int Find(int x) { return p[x] == x ? x : p[x] = Find(p[x]); }
  void Unite(int a, int b) { p[Find(a)] = Find(b); }
};

void Components(const collision::CollisionModel& model, const kinematics::RobotModel& robot,
                double range, int n_nodes) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<kinematics::Joints> nodes;
  while (static_cast<int>(nodes.size()) < n_nodes) {
    kinematics::Joints q;
    for (int j = 0; j < 6; ++j) {
      const double lo = std::max(robot.lower[j], -range), hi = std::min(robot.upper[j], range);
      q[j] = lo + u(rng) * (hi - lo);
    }
    if (model.IsFree(q)) nodes.push_back(q);
  }
  Dsu dsu(n_nodes);
  auto free_motion = [&](const kinematics::Joints& a, const kinematics::Joints& b) {
    const int n = static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / (M_PI / 180))) + 1;
    for (int i = 1; i < n; ++i) if (!model.IsFree(a + (b - a) * (double(i) / n))) return false;
    return true;
  };
  for (int i = 0; i < n_nodes; ++i) {
    std::vector<std::pair<double, int>> d;
    for (int j = 0; j < n_nodes; ++j) if (j != i) d.push_back({(nodes[j] - nodes[i]).norm(), j});
    std::partial_sort(d.begin(), d.begin() + 12, d.end());
    for (int k = 0; k < 12; ++k) {
      const int j = d[k].second;
      if (dsu.Find(i) != dsu.Find(j) && free_motion(nodes[i], nodes[j])) dsu.Unite(i, j);
    }
  }
  std::map<int, std::vector<int>> comp;
  for (int i = 0; i < n_nodes; ++i) comp[dsu.Find(i)].push_back(i);
  std::vector<std::vector<int>> big;
  for (auto& [r, m] : comp) big.push_back(m);
  std::sort(big.begin(), big.end(), [](auto& a, auto& b) { return a.size() > b.size(); });
  double same = 0;
  for (auto& m : big) same += double(m.size()) * m.size() / (double(n_nodes) * n_nodes);
  std::printf("range +-%.2f: %d nodes, %zu components; P(random pair in one component) = %.2f\n",
              range, n_nodes, big.size(), same);
  for (size_t c = 0; c < std::min<size_t>(big.size(), 8); ++c) {
    kinematics::Joints lo = kinematics::Joints::Constant(1e9), hi = -lo;
    for (int i : big[c]) { lo = lo.cwiseMin(nodes[i]); hi = hi.cwiseMax(nodes[i]); }
    std::printf("  comp %zu: %zu nodes; q range", c, big[c].size());
    for (int j = 0; j < 6; ++j) std::printf(" [%.1f,%.1f]", lo[j], hi[j]);
    std::printf("\n");
  }
}


// Why a configuration cannot be left: its check in both contexts, the pairs that block small
// random moves (sigma 0.02 / 0.05 / 0.2 rad) and single-joint moves, and the link frame origins.
void Escape(const collision::CollisionModel& model, const kinematics::RobotModel& robot,
            const kinematics::Joints& q) {
  for (const char* h : {"", "box"}) {
    const auto r = model.Check(q, h);
    std::printf("context '%s': %s %s/%s\n", h, r.in_collision ? "COLLIDES" : "free",
                r.body_a.c_str(), r.body_b.c_str());
  }
  const auto frames = kinematics::LinkFrames(robot, q);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p = frames[i].translation(), z = frames[i].linear().col(2);
    std::printf("  frame %d origin (%.3f %.3f %.3f) z (%.2f %.2f %.2f)\n", i, p.x(), p.y(), p.z(),
                z.x(), z.y(), z.z());
  }
  for (const char* h : {"", "box"}) {
    for (double sigma : {0.02, 0.05, 0.2}) {
      std::mt19937_64 rng(3);
      std::normal_distribution<double> n(0, 1);
      std::map<std::string, int> block;
      int free = 0;
      for (int k = 0; k < 2000; ++k) {
        kinematics::Joints p = q;
        for (int j = 0; j < 6; ++j) p[j] += sigma * n(rng);
        const auto r = model.Check(p, h);
        if (r.in_collision) block[r.body_a + "/" + r.body_b]++; else ++free;
      }
      std::printf("context '%s' sigma %.2f: free %.1f%%;", h, sigma, free / 20.0);
      for (auto& [k, c] : block) std::printf(" %s:%d", k.c_str(), c);
      std::printf("\n");
    }
    for (int j = 0; j < 6; ++j) {
      std::printf("  '%s' joint %d:", h, j);
      for (double d : {-0.3, -0.1, -0.03, 0.03, 0.1, 0.3}) {
        kinematics::Joints p = q;
        p[j] += d;
        const auto r = model.Check(p, h);
        std::printf(" %+.2f:%s", d, r.in_collision ? (r.body_a + "/" + r.body_b).c_str() : "ok");
      }
      std::printf("\n");
    }
  }
}

// Each configuration of a file (6 numbers a line) checked in both contexts: the first and last
// colliding index per context, and the pairs.
void CheckFile(const collision::CollisionModel& model, const char* path) {
  std::FILE* f = std::fopen(path, "r");
  if (!f) { std::printf("cannot open %s\n", path); return; }
  std::vector<kinematics::Joints> qs;
  kinematics::Joints q;
  while (std::fscanf(f, "%lf %lf %lf %lf %lf %lf", &q[0], &q[1], &q[2], &q[3], &q[4], &q[5]) == 6) qs.push_back(q);
  std::fclose(f);
  for (const char* h : {"", "box"}) {
    std::map<std::string, int> block;
    int first = -1, last = -1;
    for (size_t i = 0; i < qs.size(); ++i) {
      const auto r = model.Check(qs[i], h);
      if (!r.in_collision) continue;
      if (first < 0) first = static_cast<int>(i);
      last = static_cast<int>(i);
      block[r.body_a + "/" + r.body_b]++;
    }
    std::printf("context '%s': %zu configs, colliding %d..%d;", h, qs.size(), first, last);
    for (auto& [k, c] : block) std::printf(" %s:%d", k.c_str(), c);
    std::printf("\n");
  }
}

// From `start` (empty-handed) to every collision-free IK solution of a TCP pose: how free the goal's
// neighbourhood is (sigma 0.05 rad) and whether RRTConnect joins them in 2 s / 10 s.
void Goals(const collision::CollisionModel& model, const kinematics::RobotModel& robot,
           const kinematics::Joints& start, const Eigen::Isometry3d& tcp) {
  path::PlanningSpace s;
  s.lower = robot.lower;
  s.upper = robot.upper;
  s.v_max = robot.v_max;
  s.a_max = robot.a_max;
  s.check = [&model](const path::Joints& q) {
    const auto r = model.Check(q);
    return r.in_collision ? path::StateCheck{false, r.body_a, r.body_b} : path::StateCheck{};
  };
  const auto local_free = [&](const kinematics::Joints& q) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n(0, 1);
    int free = 0;
    for (int k = 0; k < 500; ++k) {
      kinematics::Joints p = q;
      for (int j = 0; j < 6; ++j) p[j] += 0.05 * n(rng);
      free += model.IsFree(p);
    }
    return free / 5.0;
  };
  std::printf("start local free %.1f%%\n", local_free(start));
  for (const auto& sol : kinematics::SolveIk(robot, tcp).solutions) {
    const auto r = model.Check(sol.q);
    std::printf("branch %d q", sol.branch);
    for (int j = 0; j < 6; ++j) std::printf(" %.3f", sol.q[j]);
    if (r.in_collision) { std::printf(": collides %s/%s\n", r.body_a.c_str(), r.body_b.c_str()); continue; }
    std::printf(": local free %.1f%%;", local_free(sol.q));
    for (double budget : {2.0, 10.0}) {
      const auto t0 = std::chrono::steady_clock::now();
      path::RrtOptions o;
      const auto res = path::PlanRrtConnect(
          s, start, sol.q, t0 + std::chrono::milliseconds(static_cast<int>(budget * 1000)), o);
      std::printf(" rrt %.0fs: %s (%.2f s)", budget,
                  res.status == path::RrtStatus::kFound ? "found" : "timeout",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (res.status == path::RrtStatus::kFound) break;
    }
    std::printf("\n");
  }
}

int main(int argc, char** argv) {
  const config::CellFile file = path::testing::LoadDemoCell();
  const kinematics::RobotModel robot = kinematics::RobotFromProto(file.robot);
  const collision::CellModel cell = collision::CellFromProto(file.cell);
  const auto model_ptr = collision::CollisionModelFromProto(file.robot, file.cell);
  const collision::CollisionModel& model = *model_ptr;
  if (argc == 8 && std::string(argv[1]) == "--escape") {
    kinematics::Joints q;
    for (int j = 0; j < 6; ++j) q[j] = std::atof(argv[2 + j]);
    Escape(model, robot, q);
    return 0;
  }
  if (argc == 3 && std::string(argv[1]) == "--check-file") {
    CheckFile(model, argv[2]);
    return 0;
  }
  if (argc == 24 && std::string(argv[1]) == "--goals") {
    kinematics::Joints q;
    for (int j = 0; j < 6; ++j) q[j] = std::atof(argv[2 + j]);
    Eigen::Matrix4d m;
    for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = std::atof(argv[8 + k]);
    Eigen::Isometry3d tcp(m);
    Goals(model, robot, q, tcp);
    return 0;
  }
  if (argc > 1) {
    Components(model, robot, M_PI, 1500);
    Components(model, robot, 2 * M_PI, 1500);
    return 0;
  }
  for (const char* h : {"", "box"}) {
    std::printf("context '%s'; self pairs checked:", h);
    for (auto& [a, b] : model.CheckedSelfPairs(h)) std::printf(" %s/%s", a.c_str(), b.c_str());
    std::printf("\n");
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(0, 1);
    std::normal_distribution<double> n(0, 1);
    std::map<std::string, int> block, uni;
    int free = 0, total = 0, pert_free = 0, pert_total = 0;
    while (free < 200) {
      kinematics::Joints q;
      for (int j = 0; j < 6; ++j) q[j] = robot.lower[j] + u(rng) * (robot.upper[j] - robot.lower[j]);
      ++total;
      auto r = model.Check(q, h);
      if (r.in_collision) { uni[r.body_a + "/" + r.body_b]++; continue; }
      ++free;
      for (int k = 0; k < 50; ++k) {
        kinematics::Joints p = q;
        for (int j = 0; j < 6; ++j) p[j] += 0.1 * n(rng);
        ++pert_total;
        auto rp = model.Check(p, h);
        if (!rp.in_collision) ++pert_free; else block[rp.body_a + "/" + rp.body_b]++;
      }
    }
    std::printf("uniform free %d/%d; perturbation (sigma 0.1 rad) free %.1f%%\n", free, total,
                100.0 * pert_free / pert_total);
    std::printf("uniform blocked by:\n");
    for (auto& [k, c] : uni) std::printf("  %6d %s\n", c, k.c_str());
    std::printf("perturbations blocked by:\n");
    for (auto& [k, c] : block) std::printf("  %6d %s\n", c, k.c_str());
  }
}
