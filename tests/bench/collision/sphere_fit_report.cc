// Per link of the real UR5 and UR10: the fitted spheres (count, padding bound, measured padding,
// fit time) and, for the UR5, today's capsule model measured the same way: how far the real mesh
// sticks out of it (does it cover?) and its padding (how far it reaches out of the mesh).
// Usage: sphere_fit_report   (prints a markdown table)
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/collision/collision_model.h"
#include "common/collision/mesh_bvh.h"
#include "common/collision/sphere_fit.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "tests/support/ur_robots.h"

namespace cellplan::collision {
namespace {

TriangleMesh Transformed(const TriangleMesh& m, const Eigen::Isometry3d& t) {
  TriangleMesh out = m;
  for (auto& v : out.vertices) v = t * v;
  return out;
}

// Mesh points outside the capsule (depth), and capsule surface points' distance to the mesh
// (outside the solid): the same two measures as for the spheres.
void MeasureCapsule(const CollisionModel::ArmPrimitive& c, const TriangleMesh& mesh, double* sticks_out,
                    double* padding) {
  const Eigen::Vector3d axis = c.pose.linear().col(2);
  const Eigen::Vector3d p0 = c.pose.translation() - c.half_length * axis;
  const Eigen::Vector3d p1 = c.pose.translation() + c.half_length * axis;
  *sticks_out = 0;
  for (const Eigen::Vector3d& p : SampleSurface(mesh, 0.002)) {
    double out;
    if (c.capsule) {
      out = std::sqrt(SegmentSegmentDistanceSquared(p, p, p0, p1)) - c.radius;
    } else {
      const Eigen::Vector3d l = c.pose.inverse() * p;
      out = std::max(std::hypot(l.x(), l.y()) - c.radius, std::abs(l.z()) - c.half_length);
    }
    *sticks_out = std::max(*sticks_out, out);
  }
  *padding = 0;
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  for (int i = 0; i <= 40; ++i) {
    for (int k = 0; k < 48; ++k) {
      const double phi = 2 * M_PI * k / 48;
      const Eigen::Vector3d side = std::cos(phi) * u + std::sin(phi) * v;
      const Eigen::Vector3d p = p0 + (p1 - p0) * (i / 40.0) + c.radius * side;
      if (InsideMesh(mesh, p)) continue;
      *padding = std::max(*padding, DistanceToSurface(mesh, p));
    }
  }
  const Eigen::Vector3d ends[2] = {p0 - c.radius * axis, p1 + c.radius * axis};
  for (const Eigen::Vector3d& cap : ends) {
    if (!c.capsule || InsideMesh(mesh, cap)) continue;
    *padding = std::max(*padding, DistanceToSurface(mesh, cap));
  }
}

int Main() {
  std::printf("| robot | link | triangles | spheres | padding bound (mm) | measured padding (mm) | fit (ms) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  const SphereFitOptions options;
  for (const std::string model : {"ur5", "ur10"}) {
    const v1::RobotModel msg = testing::LoadUrRobot(model);
    const RobotGeometry geometry = RobotGeometryFromProto(msg, "robot");
    for (const RobotLink& link : geometry.links) {
      for (const LinkShape& shape : link.shapes) {
        const auto t0 = std::chrono::steady_clock::now();
        const SphereSet s = FitSpheres(shape.shape.mesh, options, link.name);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        std::printf("| %s | %s | %zu | %d | %.1f | %.1f | %.0f |\n", model.c_str(), link.name.c_str(),
                    shape.shape.mesh.triangles.size(), s.size(), 1000 * options.padding,
                    1000 * MeasurePadding(s, shape.shape.mesh), ms);
      }
    }
  }
  // Today's capsules (UR5 preset) against the real meshes, both placed at q = 0 in the cell frame
  // (the URDF chain and the preset agree to 1e-9 there and everywhere).
  std::printf("\n| UR5 capsule body | real link | radius (mm) | mesh sticks out by (mm) | capsule padding (mm) |\n");
  std::printf("|---|---|---|---|---|\n");
  const kinematics::Joints q0 = kinematics::Joints::Zero();
  const CollisionModel capsules(kinematics::MakePresetRobot("ur5"), CellModel{});
  const v1::RobotModel msg = testing::LoadUrRobot("ur5");
  const kinematics::RobotModel urdf = kinematics::RobotFromProto(msg);
  const RobotGeometry geometry = RobotGeometryFromProto(msg, "robot");
  const auto frames = kinematics::LinkFrames(urdf, q0);
  const auto prims = capsules.ArmPrimitives(q0);
  bool covers = true;
  for (size_t i = 0; i < prims.size() && i < geometry.links.size(); ++i) {
    const RobotLink& link = geometry.links[i];
    const TriangleMesh world = Transformed(link.shapes[0].shape.mesh, frames[link.frame] * link.shapes[0].origin);
    double out = 0, pad = 0;
    MeasureCapsule(prims[i], world, &out, &pad);
    covers = covers && out <= 0;
    std::printf("| %s | %s | %.0f | %.1f | %.1f |\n", prims[i].name.c_str(), link.name.c_str(),
                1000 * prims[i].radius, 1000 * std::max(0.0, out), 1000 * pad);
  }
  std::printf("\nThe capsule model %s the real UR5 meshes.\n", covers ? "covers" : "does NOT cover");
  return 0;
}

}  // namespace
}  // namespace cellplan::collision

int main() { return cellplan::collision::Main(); }
