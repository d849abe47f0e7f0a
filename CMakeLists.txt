cmake_minimum_required(VERSION 3.25)
project(cellplan VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(CELLPLAN_BUILD_TESTS "Build tests" ON)
option(CELLPLAN_BUILD_BENCH "Build benchmarks" ON)

find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(cppzmq REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(ompl REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(assimp REQUIRED)

# OMPL ships only variables; wrap them in a target so consumers link PRIVATE like any other dep.
add_library(ompl_iface INTERFACE)
target_include_directories(ompl_iface SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(ompl_iface INTERFACE ${OMPL_LIBRARIES})

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(services/ik)
add_subdirectory(services/sequencing)
add_subdirectory(services/path)
add_subdirectory(gateway)

if(CELLPLAN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
