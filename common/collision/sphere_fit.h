#pragma once
// A conservative set of spheres fitted to a closed triangle mesh: every point of the mesh surface
// lies inside the union, and no point of the union is farther than `padding` from the solid.
//
// Why it is conservative: each sphere is centred at an interior point c with radius
// dist(c, surface) + padding. The ball of radius dist(c, surface) lies inside the solid, so the
// sphere lies inside the solid grown by `padding`. Coverage: the surface is sampled on every
// triangle at spacing <= `sample_spacing`, so every surface point is within sample_spacing of a
// sample; each sample is covered with that much to spare.
//
// Stored as plain arrays (structure of arrays, one per link), the form a vectorised checker reads.
#include <vector>

#include "common/collision/cell_model.h"

namespace cellplan::collision {

struct SphereSet {
  std::vector<double> cx, cy, cz, r;  // centres and radii, in the mesh frame
  int size() const { return static_cast<int>(r.size()); }
};

struct SphereFitOptions {
  double padding = 0.012;        // m: the union reaches at most this far out of the solid
  double sample_spacing = 0.004;  // m: surface samples for the fit (coverage has this to spare)
  double grid = 0.01;            // m: interior candidate centres
};

// Throws StatusError(INVALID_ARGUMENT, field) for an empty mesh.
SphereSet FitSpheres(const TriangleMesh& mesh, const SphereFitOptions& options,
                     const std::string& field);

// Points on the surface: every vertex and a barycentric grid on each triangle with neighbouring
// points at most `spacing` apart.
std::vector<Eigen::Vector3d> SampleSurface(const TriangleMesh& mesh, double spacing);

// Largest distance from the union's boundary (sampled, `directions` per sphere) to the mesh
// surface, over boundary points outside the solid: the padding actually reached.
double MeasurePadding(const SphereSet& spheres, const TriangleMesh& mesh, int directions = 200);

// Even-odd ray tests along two oblique directions, which must agree (a mesh with holes answers
// false where they differ): a candidate centre outside the solid would break the padding bound.
// Distance from p to the nearest point of the mesh surface (every triangle; for reports and tests).
double DistanceToSurface(const TriangleMesh& mesh, const Eigen::Vector3d& p);
bool InsideMesh(const TriangleMesh& mesh, const Eigen::Vector3d& p);

}  // namespace cellplan::collision
