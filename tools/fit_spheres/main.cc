// cellplan-fit-spheres: fits the covering spheres of a robot's link meshes once (sphere_fit.h),
// checks that they cover every vertex and 2 mm surface samples, measures their padding, and writes
// the file a cell pins with robot.spheres (sphere_file.h). Services never fit spheres.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "common/collision/cell_model.h"
#include "common/collision/sphere_fit.h"
#include "common/config/sphere_file.h"
#include "common/config/urdf_robot.h"
#include "common/status/status.h"

namespace {

using namespace cellplan;

// Points of the mesh (every vertex, 2 mm samples) outside the union of the spheres.
int Uncovered(const collision::SphereSet& s, const collision::TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> points = collision::SampleSurface(mesh, 0.002);
  points.insert(points.end(), mesh.vertices.begin(), mesh.vertices.end());
  int missed = 0;
  for (const Eigen::Vector3d& p : points) {
    bool in = false;
    for (int k = 0; k < s.size() && !in; ++k) {
      in = (p - Eigen::Vector3d(s.cx[k], s.cy[k], s.cz[k])).squaredNorm() <= s.r[k] * s.r[k];
    }
    missed += in ? 0 : 1;
  }
  return missed;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cellplan-fit-spheres: covering spheres of a URDF's link meshes, pinned in a file"};
  config::UrdfRobotSource src;
  std::vector<std::string> packages;
  std::string out_path;
  collision::SphereFitOptions options;
  app.add_option("--urdf", src.urdf_path, "the URDF")->required();
  app.add_option("--base-link", src.base_link, "chain root")->default_val("base_link");
  app.add_option("--tip-link", src.tip_link, "flange link")->default_val("tool0");
  app.add_option("--package", packages, "NAME=FOLDER for package:// URIs (repeatable)");
  app.add_option("--padding", options.padding, "m: how far the union may reach out of the mesh")
      ->default_val(options.padding)->check(CLI::Range(0.001, 0.1));
  app.add_option("--spacing", options.sample_spacing, "m: surface sample spacing of the fit")
      ->default_val(options.sample_spacing)->check(CLI::Range(0.0005, 0.02));
  app.add_option("--grid", options.grid, "m: spacing of the interior candidate centres")
      ->default_val(options.grid)->check(CLI::Range(0.002, 0.05));
  app.add_option("--out", out_path, "output YAML")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    config::AddPackagePaths(packages, "--package", &src);
    v1::RobotModel robot;
    config::LoadUrdfRobot(src, "urdf", &robot);
    config::SphereFile file;
    std::ostringstream header;
    header << "Covering spheres of the link meshes of " << src.urdf_path << ", fitted by cellplan-fit-spheres\n"
           << "(common/collision/sphere_fit.h: interior centres, radius = distance to the surface + padding,\n"
           << "greedy set cover of surface samples; checked to cover every vertex and 2 mm samples).\n"
           << "Pinned by a cell file as robot.spheres; mesh_hash is config::MeshContentHash of the mesh.\n"
           << "Regenerate: cellplan-fit-spheres --urdf " << src.urdf_path << " --base-link " << src.base_link
           << " --tip-link " << src.tip_link;
    for (const std::string& p : packages) header << " --package " << p;
    header << " --padding " << options.padding << " --spacing " << options.sample_spacing << " --grid "
           << options.grid << " --out " << out_path;
    file.header = header.str();
    file.padding_bound = options.padding;
    file.sample_spacing = options.sample_spacing;
    std::printf("| link | collision | triangles | spheres | measured padding (mm) | fit (ms) |\n|---|---|---|---|---|---|\n");
    for (const v1::RobotLink& link : robot.links()) {
      for (int k = 0; k < link.collision_size(); ++k) {
        const v1::Shape& shape = link.collision(k).shape();
        if (!shape.has_mesh()) continue;
        const std::string field = link.name() + ".collision[" + std::to_string(k) + "]";
        const collision::TriangleMesh mesh = collision::ShapeFromProto(shape, field).mesh;
        const auto t0 = std::chrono::steady_clock::now();
        config::SphereFileEntry e;
        e.spheres = collision::FitSpheres(mesh, options, field);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        if (const int missed = Uncovered(e.spheres, mesh); missed > 0) {
          std::fprintf(stderr, "%s: %d surface points not covered: the fit is broken\n", field.c_str(), missed);
          return 1;
        }
        e.link = link.name();
        e.collision = k;
        e.mesh_hash = config::MeshContentHash(shape.mesh());
        e.triangles = static_cast<int>(mesh.triangles.size());
        e.padding = collision::MeasurePadding(e.spheres, mesh);
        std::printf("| %s | %d | %d | %d | %.1f | %.0f |\n", link.name().c_str(), k, e.triangles, e.spheres.size(),
                    1000 * e.padding, ms);
        std::fflush(stdout);
        file.entries.push_back(std::move(e));
      }
    }
    if (!config::WriteSphereFile(file, out_path)) {
      std::fprintf(stderr, "cannot write '%s'\n", out_path.c_str());
      return 1;
    }
    std::printf("%zu shapes written to %s\n", file.entries.size(), out_path.c_str());
  } catch (const StatusError& e) {
    std::fprintf(stderr, "%s\n", e.status().ToString().c_str());
    return 2;
  }
  return 0;
}
