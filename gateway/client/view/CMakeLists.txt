# `cellplan view`: the viewer's data (computed with the C++ kinematics and collision model) and the
# self-contained HTML page around it. The page template, its script and three.js are embedded at
# build time, so writing a page reads no host file.
find_file(CELLPLAN_THREE_JS three.min.js
  PATHS /usr/share/javascript/three ${PROJECT_SOURCE_DIR}/node_modules/three/build NO_DEFAULT_PATH)
find_file(CELLPLAN_ORBIT_CONTROLS_JS OrbitControls.js
  PATHS /usr/share/javascript/three/examples/js/controls
        ${PROJECT_SOURCE_DIR}/node_modules/three/examples/js/controls NO_DEFAULT_PATH)
if(NOT CELLPLAN_THREE_JS OR NOT CELLPLAN_ORBIT_CONTROLS_JS)
  message(FATAL_ERROR "three.js not found: install Debian's libjs-three (./cellplan.sh build does)")
endif()

set(_assets
  "ViewPageTemplate=${CMAKE_CURRENT_SOURCE_DIR}/viewer.html"
  "ViewAppScript=${CMAKE_CURRENT_SOURCE_DIR}/viewer.js"
  "ThreeJs=${CELLPLAN_THREE_JS}"
  "OrbitControlsJs=${CELLPLAN_ORBIT_CONTROLS_JS}")
set(_generated ${CMAKE_CURRENT_BINARY_DIR}/view_assets.cc)
add_custom_command(
  OUTPUT ${_generated}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_generated} "-DASSETS=${_assets}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake ${CMAKE_CURRENT_SOURCE_DIR}/viewer.html
          ${CMAKE_CURRENT_SOURCE_DIR}/viewer.js ${CELLPLAN_THREE_JS} ${CELLPLAN_ORBIT_CONTROLS_JS}
  COMMENT "Embedding the viewer page and three.js"
  VERBATIM)

add_library(cellplan_view STATIC
  view_data.cc
  float32_base64.cc
  plan_fields.cc
  plan_segments.cc
  shape_json.cc
  robot_bodies_json.cc
  cell_json.cc
  trajectory_json.cc
  workpieces_json.cc
  view_page.cc
  ${_generated})
target_include_directories(cellplan_view PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_view
  PUBLIC proto cellplan_status cellplan_kinematics cellplan_collision nlohmann_json::nlohmann_json
         Eigen3::Eigen
  PRIVATE cellplan_client)
