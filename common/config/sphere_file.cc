#include "common/config/sphere_file.h"

#include <yaml-cpp/yaml.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/status/status.h"

namespace cellplan::config {

std::string MeshContentHash(const v1::Mesh& mesh) {
  uint64_t h = 0xcbf29ce484222325ULL;
  const auto mix = [&h](const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 0x100000001b3ULL;
    }
  };
  const uint64_t n = mesh.stl().size();
  mix(&n, sizeof n);
  mix(mesh.stl().data(), mesh.stl().size());
  const double scale = mesh.scale();
  mix(&scale, sizeof scale);
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016" PRIx64, h);
  return buf;
}

bool WriteSphereFile(const SphereFile& file, const std::string& path) {
  std::ofstream out(path);
  std::istringstream header(file.header);
  for (std::string line; std::getline(header, line);) out << "#" << (line.empty() ? "" : " ") << line << "\n";
  char buf[160];
  std::snprintf(buf, sizeof buf, "padding_bound: %.17g\nsample_spacing: %.17g\nshapes:\n", file.padding_bound,
                file.sample_spacing);
  out << buf;
  for (const SphereFileEntry& e : file.entries) {
    out << "  - link: " << e.link << "\n    collision: " << e.collision << "\n    mesh_hash: \""
        << e.mesh_hash << "\"\n    triangles: " << e.triangles << "\n";
    std::snprintf(buf, sizeof buf, "    padding: %.6f  # m, measured\n", e.padding);
    out << buf << "    count: " << e.spheres.size() << "\n    spheres:  # [x, y, z, radius] in the mesh frame, m\n";
    for (int i = 0; i < e.spheres.size(); ++i) {
      std::snprintf(buf, sizeof buf, "      - [%.17g, %.17g, %.17g, %.17g]\n", e.spheres.cx[i], e.spheres.cy[i],
                    e.spheres.cz[i], e.spheres.r[i]);
      out << buf;
    }
  }
  out.close();
  return static_cast<bool>(out);
}

void ApplySphereFile(const std::string& path, const std::string& field, v1::RobotModel* robot) {
  const std::string where = "sphere file '" + path + "'";
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    ThrowInvalidArgument(field, "cannot read " + where + ": " + e.msg);
  }
  const YAML::Node shapes = doc["shapes"];
  if (!shapes || !shapes.IsSequence()) ThrowInvalidArgument(field, where + " has no list 'shapes'");
  for (size_t i = 0; i < shapes.size(); ++i) {
    const YAML::Node e = shapes[i];
    const std::string at = where + " shapes[" + std::to_string(i) + "]";
    try {
      if (!e.IsMap() || !e["link"] || !e["collision"] || !e["mesh_hash"] || !e["count"] || !e["spheres"] ||
          !e["spheres"].IsSequence()) {
        ThrowInvalidArgument(field, at + ": expected {link, collision, mesh_hash, count, spheres}");
      }
      const std::string link = e["link"].as<std::string>();
      const int k = e["collision"].as<int>();
      v1::RobotLink* target = nullptr;
      for (auto& l : *robot->mutable_links()) {
        if (l.name() == link) target = &l;
      }
      if (!target) ThrowInvalidArgument(field, at + ": link '" + link + "' is not a link of the robot");
      if (k < 0 || k >= target->collision_size()) {
        ThrowInvalidArgument(field, at + ": link '" + link + "' has no collision[" + std::to_string(k) + "]");
      }
      v1::LinkShape* shape = target->mutable_collision(k);
      if (!shape->shape().has_mesh()) {
        ThrowInvalidArgument(field, at + ": link '" + link + "' collision[" + std::to_string(k) + "] is not a mesh");
      }
      const std::string want = MeshContentHash(shape->shape().mesh());
      const std::string have = e["mesh_hash"].as<std::string>();
      if (have != want) {
        ThrowInvalidArgument(field, at + ": stale spheres for link '" + link + "' collision[" + std::to_string(k) +
                                        "]: fitted to mesh " + have + ", the URDF's mesh is " + want +
                                        " (regenerate the file with cellplan-fit-spheres, see its header)");
      }
      const YAML::Node list = e["spheres"];
      if (e["count"].as<size_t>() != list.size()) {
        ThrowInvalidArgument(field, at + ": count " + e["count"].as<std::string>() + " but " +
                                        std::to_string(list.size()) + " spheres listed");
      }
      shape->clear_spheres();
      for (size_t s = 0; s < list.size(); ++s) {
        const YAML::Node v = list[s];
        if (!v.IsSequence() || v.size() != 4) {
          ThrowInvalidArgument(field, at + ".spheres[" + std::to_string(s) + "]: expected [x, y, z, radius]");
        }
        v1::CoveringSphere* c = shape->add_spheres();
        c->set_x(v[0].as<double>());
        c->set_y(v[1].as<double>());
        c->set_z(v[2].as<double>());
        c->set_radius(v[3].as<double>());
      }
    } catch (const YAML::Exception& ex) {
      ThrowInvalidArgument(field, at + ": " + ex.msg);
    }
  }
}

}  // namespace cellplan::config
