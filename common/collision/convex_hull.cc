#include "common/collision/convex_hull.h"

#include <cstdio>
#include <cstdlib>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace cellplan::collision {

ConvexHull HullOf(const std::vector<Eigen::Vector3d>& points) {
  ConvexHull out;
  const auto all = [&] {
    out.vertices = points;
    out.volume = 0;
    out.planes.clear();
    return out;
  };
  if (points.size() < 4) return all();
  std::vector<coordT> coords;
  coords.reserve(points.size() * 3);
  for (const Eigen::Vector3d& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  // Qhull reports a degenerate input on its error stream: keep it in memory, never on stderr.
  char* err_buf = nullptr;
  size_t err_len = 0;
  FILE* err = open_memstream(&err_buf, &err_len);
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, err);
  char options[] = "qhull";
  const int code = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False, options,
                                nullptr, err);
  if (code == 0) {
    qh_getarea(qh, qh->facet_list);
    out.volume = qh->totvol;
    facetT* facet;
    FORALLfacets {
      out.planes.emplace_back(facet->normal[0], facet->normal[1], facet->normal[2], facet->offset);
    }
    vertexT* vertex;
    FORALLvertices {
      const int id = qh_pointid(qh, vertex->point);
      if (id >= 0 && id < static_cast<int>(points.size())) out.vertices.push_back(points[id]);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (err) fclose(err);
  free(err_buf);
  if (code != 0 || out.vertices.size() < 4) return all();
  return out;
}

}  // namespace cellplan::collision
