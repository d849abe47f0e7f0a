#pragma once
// A conservative set of spheres fitted to a closed triangle mesh: every point of the mesh surface
// lies inside the union, and no point of the union is farther than `padding` from the solid.
//
// Why it is conservative: each sphere is centred at an interior point c with radius
// dist(c, surface) + padding (a point of the medial-axis-like interior grid), or on the surface with
// radius `padding` where no interior candidate reaches (thin walls). The ball of radius
// dist(c, surface) lies inside the solid, so every sphere lies inside the solid grown by `padding`.
// Coverage: the surface is sampled on every triangle at spacing <= `sample_spacing`, so every
// surface point is within sample_spacing / sqrt(3) of a sample; each sample is covered with that
// much to spare. A greedy set cover picks the candidate covering most uncovered samples first.
// Inside/outside is the generalised winding number, robust to meshes that are not watertight.
//
// Stored as plain arrays (structure of arrays, one per link), the form a vectorised checker reads.
#include <vector>

#include "common/collision/cell_model.h"
#include "common/collision/sphere_set.h"

namespace cellplan::collision {

struct SphereFitOptions {
  double padding = 0.015;        // m: the union reaches at most this far out of the solid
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

// Distance from p to the nearest point of the mesh surface (every triangle; for reports and tests).
double DistanceToSurface(const TriangleMesh& mesh, const Eigen::Vector3d& p);
// Generalised winding number |w| > 1/2 (either triangle orientation): a candidate centre outside
// the solid would break the padding bound. Robust to small holes and cracks in the mesh.
bool InsideMesh(const TriangleMesh& mesh, const Eigen::Vector3d& p);

}  // namespace cellplan::collision
