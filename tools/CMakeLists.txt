add_executable(cellplan-robot-pairs robot_pairs/main.cc)
target_link_libraries(cellplan-robot-pairs PRIVATE cellplan_collision cellplan_config CLI11::CLI11)
add_executable(cellplan-fit-spheres fit_spheres/main.cc)
target_link_libraries(cellplan-fit-spheres PRIVATE cellplan_collision cellplan_config CLI11::CLI11)
