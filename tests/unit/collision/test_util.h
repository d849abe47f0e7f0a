#pragma once
// Helpers shared by the collision tests: tool-down TCP poses, STL writers, the demo cell.
#include <Eigen/Geometry>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "common/collision/cell_model.h"

namespace cellplan::collision::testing {

// TCP at `p`, tool z pointing down, tool x along world x rotated by `yaw` about world z.
inline Eigen::Isometry3d ToolDown(const Eigen::Vector3d& p, double yaw = 0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               Eigen::Vector3d(1, -1, -1).asDiagonal();
  t.translation() = p;
  return t;
}

inline std::string AsciiStl(const TriangleMesh& m) {
  std::string s = "solid t\n";
  char buf[256];
  for (const auto& t : m.triangles) {
    s += " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto& v = m.vertices[t[k]];
      std::snprintf(buf, sizeof(buf), "   vertex %.9g %.9g %.9g\n", v.x(), v.y(), v.z());
      s += buf;
    }
    s += "  endloop\n endfacet\n";
  }
  return s + "endsolid t\n";
}

inline std::string BinaryStl(const TriangleMesh& m) {
  std::string s(80, ' ');
  const uint32_t n = static_cast<uint32_t>(m.triangles.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : m.triangles) {
    float f[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c) f[3 + 3 * k + c] = static_cast<float>(m.vertices[t[k]][c]);
    }
    s.append(reinterpret_cast<const char*>(f), sizeof(f));
    s.append(2, '\0');
  }
  return s;
}

// A closed tetrahedron with its base on z = 0, apex at z = h.
inline TriangleMesh Tetrahedron(double a, double h) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {a, 0, 0}, {0, a, 0}, {0, 0, h}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  return m;
}

inline void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

}  // namespace cellplan::collision::testing
