# Sequencing: the library (problem model, cost model, exact DP, iterated local search, GTSP files)
# and the cellplan-seq executable.
add_library(cellplan_sequencing STATIC
  lib/precedence_graph.cc
  lib/gtsp_problem.cc
  lib/cluster_graph.cc
  lib/exact_dp.cc
  lib/layered_path.cc
  lib/nearest_neighbour.cc
  lib/ils_solver.cc
  lib/gtsp_solver.cc
  lib/sequencing_problem.cc
  lib/sequencing_solver.cc
  lib/gtsp_file.cc
  lib/instance_json.cc
  lib/sequencing_service.cc
  lib/random_instance.cc
  lib/lower_bound.cc
)
target_include_directories(cellplan_sequencing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_sequencing
  PUBLIC cellplan_status cellplan_limits cellplan_motion proto nlohmann_json::nlohmann_json)

add_executable(cellplan-seq main.cc)
target_link_libraries(cellplan-seq PRIVATE cellplan_sequencing cellplan_rpc CLI11::CLI11)
