#pragma once
// A set of spheres covering one body, as plain arrays (structure of arrays, the form a vectorised
// checker reads). Fitted by sphere_fit.h, pinned in a per-robot file, carried on the wire as
// v1::LinkShape.spheres, checked by sphere_checker.h.
#include <vector>

namespace cellplan::collision {

struct SphereSet {
  std::vector<double> cx, cy, cz, r;  // centres and radii, in the body's (mesh's) frame
  int size() const { return static_cast<int>(r.size()); }
  void Add(double x, double y, double z, double radius) {
    cx.push_back(x);
    cy.push_back(y);
    cz.push_back(z);
    r.push_back(radius);
  }
};

}  // namespace cellplan::collision
