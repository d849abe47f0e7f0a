add_library(cellplan_collision STATIC cell_model.cc collision_model.cc convex_hull.cc convex_parts.cc gjk.cc
  mesh_bvh.cc present_piece.cc sphere_checker.cc sphere_fit.cc)
target_include_directories(cellplan_collision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_collision
  PUBLIC proto cellplan_kinematics cellplan_status Eigen3::Eigen
  PRIVATE fcl assimp::assimp Qhull::qhull_r)
# The present workpieces' broad phase (issue #15), own line to keep the list above stable.
target_sources(cellplan_collision PRIVATE piece_index.cc)
