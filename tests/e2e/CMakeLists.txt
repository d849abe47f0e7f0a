# End-to-end: the real launcher, all four processes, the real client. Each test process has its own
# port range; the lock keeps clusters from competing for the two cores (timeouts, not correctness).
add_library(cellplan_e2e_support STATIC process.cc cluster.cc plan_checks.cc mesh_recheck.cc
  segment_world.cc world_recheck.cc)
target_include_directories(cellplan_e2e_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(cellplan_e2e_support PRIVATE
  CELLPLAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(cellplan_e2e_support PUBLIC nlohmann_json::nlohmann_json cellplan_kinematics
  PRIVATE cellplan_config cellplan_collision cellplan_path cellplan_test_support yaml-cpp)

# Every cluster test requires the roadmaps of the cells it plans in, built once into the shared cache.
cellplan_add_test(roadmap_cache_setup_test LABEL e2e TIMEOUT 900 LOCK e2e_cluster FIXTURE_SETUP e2e_roadmaps
  SOURCES roadmap_cache_setup_test.cc LIBS cellplan_e2e_support)
cellplan_add_test(plan_e2e_test LABEL e2e TIMEOUT 300 LOCK e2e_cluster FIXTURE_REQUIRED e2e_roadmaps SOURCES plan_e2e_test.cc
  LIBS cellplan_e2e_support yaml-cpp)

cellplan_add_test(reliability_e2e_test LABEL e2e TIMEOUT 400 LOCK e2e_cluster FIXTURE_REQUIRED e2e_roadmaps SOURCES reliability_e2e_test.cc
  LIBS cellplan_e2e_support cellplan_rpc proto)
# The viewer page in headless Chromium (Debian's chromium; tests/e2e/viewer/render_viewer.py).
cellplan_add_test(viewer_e2e_test LABEL e2e TIMEOUT 300 LOCK e2e_cluster FIXTURE_REQUIRED e2e_roadmaps SOURCES viewer_e2e_test.cc
  LIBS cellplan_e2e_support)
cellplan_add_test(bad_input_e2e_test LABEL e2e TIMEOUT 300 LOCK e2e_cluster FIXTURE_REQUIRED e2e_roadmaps SOURCES bad_input_e2e_test.cc
  LIBS cellplan_e2e_support cellplan_rpc cellplan_config proto)
cellplan_add_test(cancellation_e2e_test LABEL e2e TIMEOUT 300 LOCK e2e_cluster FIXTURE_REQUIRED e2e_roadmaps
  SOURCES cancellation_e2e_test.cc LIBS cellplan_e2e_support cellplan_rpc cellplan_client cellplan_config proto)
cellplan_add_test(blocked_grasp_e2e_test LABEL e2e TIMEOUT 300 LOCK e2e_cluster FIXTURE_REQUIRED e2e_roadmaps
  SOURCES blocked_grasp_e2e_test.cc LIBS cellplan_e2e_support)
cellplan_add_test(world_obstacle_e2e_test LABEL e2e TIMEOUT 300 LOCK e2e_cluster FIXTURE_REQUIRED e2e_roadmaps
  SOURCES world_obstacle_e2e_test.cc LIBS cellplan_e2e_support cellplan_path cellplan_collision cellplan_config)
# Issue 12's second robot: the real UR10 planned end to end (its own cluster, tests/e2e/ur10_cluster.h).
cellplan_add_test(ur10_e2e_test LABEL e2e TIMEOUT 300 LOCK e2e_cluster FIXTURE_REQUIRED e2e_roadmaps
  SOURCES ur10_e2e_test.cc LIBS cellplan_e2e_support cellplan_config cellplan_kinematics yaml-cpp)
# The e2e tests need every executable built.
foreach(t roadmap_cache_setup_test plan_e2e_test ur10_e2e_test blocked_grasp_e2e_test world_obstacle_e2e_test reliability_e2e_test bad_input_e2e_test viewer_e2e_test cancellation_e2e_test)
  foreach(exe cellplan-ik cellplan-seq cellplan-path cellplan-gateway cellplan)
    if(TARGET ${exe})
      add_dependencies(${t} ${exe})
    endif()
  endforeach()
endforeach()
# The world re-check of the e2e plans, checked itself (no cluster).
cellplan_add_test(world_recheck_test LABEL unit SOURCES world_recheck_test.cc
  LIBS cellplan_e2e_support cellplan_collision cellplan_config cellplan_kinematics)
