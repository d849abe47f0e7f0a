// cellplan-robot-pairs: computes the self-collision pairs a robot's check may skip (adjacent, never
// and always in contact over many random configurations, as MoveIt's setup assistant does) from
// its URDF geometry, and writes them to the YAML file a cell file pins with robot.self_collision.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "common/collision/collision_model.h"
#include "common/config/sphere_file.h"
#include "common/config/urdf_robot.h"
#include "common/status/status.h"

int main(int argc, char** argv) {
  using namespace cellplan;
  CLI::App app{"cellplan-robot-pairs: the self-collision pairs to skip, from a URDF's geometry"};
  config::UrdfRobotSource src;
  std::vector<std::string> packages;
  std::string out_path;
  std::string spheres_path;
  int samples = 10000;
  uint64_t seed = 1;
  double margin = 0.005;
  app.add_option("--urdf", src.urdf_path, "the URDF")->required();
  app.add_option("--base-link", src.base_link, "chain root")->default_val("base_link");
  app.add_option("--tip-link", src.tip_link, "flange link")->default_val("tool0");
  app.add_option("--package", packages, "NAME=FOLDER for package:// URIs (repeatable)");
  app.add_option("--samples", samples, "random configurations")->check(CLI::Range(100, 1000000));
  app.add_option("--seed", seed, "random seed");
  app.add_option("--margin", margin, "safety margin (m) the pairs are judged at")->check(CLI::Range(0.0, 0.1));
  app.add_option("--spheres", spheres_path,
                 "pinned covering spheres (cellplan-fit-spheres): judge the pairs on the spheres, the "
                 "geometry a cell with robot.spheres checks with; default: the exact meshes");
  app.add_option("--out", out_path, "output YAML")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    config::AddPackagePaths(packages, "--package", &src);
    v1::RobotModel robot;
    config::LoadUrdfRobot(src, "urdf", &robot);
    if (!spheres_path.empty()) {
      config::ApplySphereFile(spheres_path, "spheres", &robot);
      robot.set_collision_check(v1::COLLISION_CHECK_SPHERES);
    }
    v1::CellModel cell;
    if (margin == 0) {
      cell.set_no_safety_margin(true);
    } else {
      cell.set_safety_margin(margin);
    }
    const auto model = collision::CollisionModelFromProto(robot, cell);
    const auto pairs = collision::ComputeDisabledPairs(*model, samples, seed);
    std::ofstream out(out_path);
    out << "# Self-collision pairs to skip, computed by cellplan-robot-pairs from the URDF's collision\n"
        << "# geometry (adjacent links; pairs never / always in contact over the samples), judged on "
        << (spheres_path.empty() ? "the exact meshes" : "the covering spheres of " + spheres_path) << ".\n"
        << "# Regenerate: cellplan-robot-pairs --urdf " << src.urdf_path;
    for (const std::string& p : packages) out << " --package " << p;
    if (!spheres_path.empty()) out << " --spheres " << spheres_path;
    out << " --samples " << samples
        << " --seed " << seed << " --margin " << margin << " --out " << out_path << "\n"
        << "samples: " << samples << "\nseed: " << seed << "\nmargin: " << margin << "\n"
        << "disabled_pairs:\n";
    for (const auto& p : pairs) {
      out << "  - {a: " << p.a << ", b: " << p.b << ", reason: " << p.reason << "}\n";
    }
    if (!out) {
      std::fprintf(stderr, "cannot write '%s'\n", out_path.c_str());
      return 1;
    }
    std::printf("%zu pairs written to %s\n", pairs.size(), out_path.c_str());
  } catch (const StatusError& e) {
    std::fprintf(stderr, "%s\n", e.status().ToString().c_str());
    return 2;
  }
  return 0;
}
