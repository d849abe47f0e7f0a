// Diagnostics of the demo cell's free space (not a benchmark): for uniformly random collision-free
// configurations, how many small perturbations are free, and which body pairs block.
#include <cstdio>
#include <map>
#include <numeric>
#include <random>

#include "common/collision/collision_model.h"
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

int main(int argc, char** argv) {
  const config::CellFile file = path::testing::LoadDemoCell();
  const kinematics::RobotModel robot = kinematics::RobotFromProto(file.robot);
  const collision::CellModel cell = collision::CellFromProto(file.cell);
  const collision::CollisionModel model(robot, cell);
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
