# cellplan_add_test(NAME LABEL <unit|contract|e2e> SOURCES ... LIBS ...)
# One executable per test file group; gtest_discover_tests registers each case with its label.
function(cellplan_add_test name)
  cmake_parse_arguments(ARG "" "LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT}
    DISCOVERY_TIMEOUT 60)
endfunction()

# Each domain's tests live in their own folder; a folder is picked up once it has a CMakeLists.txt.
foreach(dir
    unit/status unit/motion unit/rpc unit/kinematics unit/collision unit/config
    unit/ik unit/sequencing unit/path unit/gateway
    contract e2e bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
