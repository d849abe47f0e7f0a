# cellplan_add_test(NAME LABEL <unit|contract|e2e> SOURCES ... LIBS ... [TIMEOUT s] [LOCK name]
#                   [FIXTURE_SETUP name] [FIXTURE_REQUIRED name])
# LOCK: tests sharing a lock never run at the same time under ctest -j.
# FIXTURE_*: CTest fixtures (a setup test runs before every test that requires it).
# gtest_discover_tests registers each case with its label.
function(cellplan_add_test name)
  cmake_parse_arguments(ARG "" "LABEL;TIMEOUT;LOCK;FIXTURE_SETUP;FIXTURE_REQUIRED" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    CELLPLAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
    CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  set(_props LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT})
  if(ARG_LOCK)
    list(APPEND _props RESOURCE_LOCK ${ARG_LOCK})
  endif()
  if(ARG_FIXTURE_SETUP)
    list(APPEND _props FIXTURES_SETUP ${ARG_FIXTURE_SETUP})
  endif()
  if(ARG_FIXTURE_REQUIRED)
    list(APPEND _props FIXTURES_REQUIRED ${ARG_FIXTURE_REQUIRED})
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES ${_props}
    DISCOVERY_TIMEOUT 60)
endfunction()

# Each domain's tests live in their own folder (unit/<domain>, contract/<service>, e2e, bench/<domain>);
# a folder is picked up once it has a CMakeLists.txt.
add_subdirectory(support)
set(_globs unit/* contract/* e2e fuzz)
if(CELLPLAN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  list(APPEND _globs bench/*)
endif()
file(GLOB _test_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${_globs})
list(SORT _test_dirs)
foreach(dir ${_test_dirs})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
