// How often the real UR5's covering spheres call a configuration colliding that its exact meshes
// find free, pair by pair, and whether they ever call free what the meshes find colliding.
//
// Same configurations for both models (uniform in the joint limits clipped to +-pi, fixed seed),
// empty-handed and holding the demo box. Models: the cell as given (deploy/demo/cell.yaml unless a
// path is passed; collision_check as pinned) and the same cell with the spheres stripped (the exact
// meshes: FCL mesh-mesh, own BVH for primitive-mesh). Both test the same pair list (the cell's
// pinned self-collision file), every pair without early exit (CollisionModel::CheckEveryPair).
//
//   build/bin/sphere_accuracy [--configs N] [--cell PATH]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>

#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/status/status.h"

namespace cellplan::collision {
namespace {

using kinematics::Joints;

struct PairStats {
  bool self = false;
  int exact = 0, spheres = 0, false_collision = 0, false_free = 0;
};

int Run(int n, const std::string& cell_path) {
  const config::CellFile file = config::LoadCellFile(cell_path);
  config::CellFile stripped = file;
  int spheres = 0;
  for (auto& link : *stripped.robot.mutable_links()) {
    for (auto& shape : *link.mutable_collision()) {
      spheres += shape.spheres_size();
      shape.clear_spheres();
    }
  }
  if (spheres == 0) {
    std::fprintf(stderr, "%s: the robot has no covering spheres\n", cell_path.c_str());
    return 2;
  }
  const auto model = CollisionModelFromProto(file.robot, file.cell);
  const auto exact = CollisionModelFromProto(stripped.robot, stripped.cell);
  const kinematics::RobotModel& robot = model->robot();
  std::mt19937_64 rng(2026);
  std::vector<Joints> qs(n);
  for (Joints& q : qs) {
    for (int j = 0; j < kinematics::kDof; ++j) {
      const double lo = std::max(robot.lower[j], -M_PI), hi = std::min(robot.upper[j], M_PI);
      q[j] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
  }
  std::map<std::string, PairStats> pairs;
  int configs = 0, exact_free = 0, called_colliding = 0, by_self = 0, by_env = 0, by_both = 0, false_free = 0;
  std::vector<std::string> holdings = {""};
  for (const auto& t : file.cell.workpiece_types()) holdings.push_back(t.name());
  for (const std::string& holding : holdings) {
    for (const Joints& q : qs) {
      const auto vs = model->CheckEveryPair(q, holding);
      const auto ve = exact->CheckEveryPair(q, holding);
      if (vs.size() != ve.size()) {
        std::fprintf(stderr, "pair lists differ\n");
        return 2;
      }
      bool e_any = false, s_self = false, s_env = false;
      for (size_t p = 0; p < vs.size(); ++p) {
        PairStats& st = pairs[vs[p].a + " / " + vs[p].b];
        st.self = vs[p].self;
        st.exact += ve[p].in_collision;
        st.spheres += vs[p].in_collision;
        st.false_collision += vs[p].in_collision && !ve[p].in_collision;
        st.false_free += !vs[p].in_collision && ve[p].in_collision;
        e_any = e_any || ve[p].in_collision;
        (vs[p].self ? s_self : s_env) |= vs[p].in_collision;
      }
      ++configs;
      if (e_any) {
        false_free += !(s_self || s_env);
        continue;
      }
      ++exact_free;
      if (s_self || s_env) {
        ++called_colliding;
        by_self += s_self && !s_env;
        by_env += s_env && !s_self;
        by_both += s_self && s_env;
      }
    }
  }
  std::printf("cell %s, %d configurations x %zu holdings (seed 2026), %d covering spheres\n\n",
              cell_path.c_str(), n, holdings.size(), spheres);
  std::printf("| pair | kind | exact colliding | spheres colliding | false collisions | false free |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const auto& [name, st] : pairs) {
    if (st.exact == 0 && st.spheres == 0) continue;
    std::printf("| %s | %s | %d | %d | %d | %d |\n", name.c_str(), st.self ? "self" : "env", st.exact,
                st.spheres, st.false_collision, st.false_free);
  }
  std::printf("\n(pairs never colliding in either model are left out)\n\n");
  std::printf("| configurations | exact-free | called colliding by the spheres | self only | env only | both | false free |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  std::printf("| %d | %d | %d (%.1f %%) | %d | %d | %d | %d |\n", configs, exact_free, called_colliding,
              exact_free ? 100.0 * called_colliding / exact_free : 0.0, by_self, by_env, by_both, false_free);
  return false_free == 0 ? 0 : 1;
}

}  // namespace
}  // namespace cellplan::collision

int main(int argc, char** argv) {
  int n = 2000;
  std::string cell = std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--configs")) {
      n = std::atoi(argv[i + 1]);
    } else if (!std::strcmp(argv[i], "--cell")) {
      cell = argv[i + 1];
    } else {
      std::fprintf(stderr, "usage: %s [--configs N] [--cell PATH]\n", argv[0]);
      return 2;
    }
  }
  if (n <= 0 || n > 1000000) {
    std::fprintf(stderr, "--configs: expected 1..1000000\n");
    return 2;
  }
  try {
    return cellplan::collision::Run(n, cell);
  } catch (const cellplan::StatusError& e) {
    std::fprintf(stderr, "%s\n", e.status().ToString().c_str());
    return 2;
  }
}
