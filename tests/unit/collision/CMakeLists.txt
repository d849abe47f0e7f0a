cellplan_add_test(collision_test LABEL unit
  SOURCES cell_model_test.cc collision_model_test.cc demo_cell_test.cc mesh_bvh_test.cc
    world_check_test.cc
    urdf_robot_test.cc sphere_fit_test.cc sphere_checker_test.cc pinned_spheres_test.cc
    convex_parts_test.cc
  LIBS cellplan_collision cellplan_config cellplan_kinematics)
