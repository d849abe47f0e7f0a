#pragma once
// The pinned covering spheres of a robot's link meshes (e.g. deploy/robots/ur5_spheres.yaml):
// fitted once per robot by cellplan-fit-spheres, read by the client's cell loader
// (robot.spheres), carried on the wire as v1::LinkShape.spheres. Each entry names the link and the
// collision element it covers and the content hash of the mesh it was fitted to, so a changed mesh
// is an error instead of spheres that no longer cover it.
#include <string>
#include <vector>

#include "cellplan/v1/types.pb.h"
#include "common/collision/sphere_set.h"

namespace cellplan::config {

// "fnv1a64:" + 16 hex digits over the mesh's wire bytes (`stl`) and its `scale`.
std::string MeshContentHash(const cellplan::v1::Mesh& mesh);

struct SphereFileEntry {
  std::string link;       // URDF link name (v1::RobotLink.name)
  int collision = 0;      // index of the <collision> element in that link
  std::string mesh_hash;  // MeshContentHash of the mesh fitted to
  int triangles = 0;
  double padding = 0;     // m, measured: largest distance from the union's boundary to the mesh
  collision::SphereSet spheres;
};

struct SphereFile {
  std::string header;  // comment lines (without '#'): how it was generated
  double padding_bound = 0, sample_spacing = 0;
  std::vector<SphereFileEntry> entries;
};

// Writes the YAML; false when the file cannot be written. Radii and centres are written exactly
// (round-trip precision), so the spheres read back are the spheres that were verified.
bool WriteSphereFile(const SphereFile& file, const std::string& path);

// Reads `path` and fills robot->links[..].collision[..].spheres. Throws
// StatusError(INVALID_ARGUMENT, field) naming the file and the entry: unreadable or malformed
// file, an unknown link or collision index, a shape that is not a mesh, a count that differs from
// the list, or a stale entry (the mesh's hash differs: the message names the link and says how to
// regenerate). Mesh shapes the file does not cover keep no spheres (they are checked exactly).
void ApplySphereFile(const std::string& path, const std::string& field, cellplan::v1::RobotModel* robot);

}  // namespace cellplan::config
