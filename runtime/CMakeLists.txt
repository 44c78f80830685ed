# runtime: the distributed runtime over the core (lib/) and the plant (sim/). The scenario (a run's
# YAML, validated), the node classes (the processes' roles as plain classes: messages in -> messages or
# rows out), their roles on a bus, the node process harness, the channel recorder, and handarm-run's
# plan, launcher, in-process run, report, replay and spy. The apps are its mains.
add_library(handarm_runtime STATIC
  handarm/config/scenario.cpp
  handarm/node/logger.cpp
  handarm/node/message_columns.cpp
  handarm/node/run_description.cpp
  handarm/node/message_checks.cpp
  handarm/node/scenario_task.cpp
  handarm/node/plant_node.cpp
  handarm/node/ik_node.cpp
  handarm/node/supervisor_node.cpp
  handarm/node/run_summary.cpp
  handarm/node/figure_table.cpp
  handarm/node/tick_window.cpp
  handarm/runtime/channel_recorder.cpp
  handarm/runtime/plant_role.cpp
  handarm/runtime/ik_role.cpp
  handarm/runtime/supervisor_role.cpp
  handarm/runtime/node_process.cpp
  handarm/runtime/robot_fingerprint.cpp
  handarm/runtime/run_monitor.cpp
  handarm/runtime/scheduling.cpp
  handarm/runtime/stop_signal.cpp
  handarm/runtime/port_reservation.cpp
  handarm/runtime/run_plan.cpp
  handarm/runtime/output_folder.cpp
  handarm/runtime/report.cpp
  handarm/runtime/run_record.cpp
  handarm/runtime/inproc.cpp
  handarm/runtime/launcher.cpp
  handarm/runtime/run.cpp
  handarm/runtime/sweep.cpp
  handarm/runtime/plot_tool.cpp
  handarm/runtime/isolation.cpp
  handarm/runtime/replay.cpp
  handarm/runtime/spy.cpp
  handarm/runtime/text_monitor.cpp
  handarm/runtime/view.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/handarm/runtime/view_assets.cpp)
target_include_directories(handarm_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(handarm_runtime
  PUBLIC handarm_config handarm_ik handarm_model handarm_io handarm_sim handarm_transport handarm_launch handarm_lcmtypes
         handarm_command_line
  PRIVATE yaml-cpp)
target_compile_options(handarm_runtime PRIVATE ${HANDARM_WARNINGS})
set_target_properties(handarm_runtime PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the Python module

# The command line every handarm program shares (header only: CLI11 and the exit codes), also for the
# tools that do not run the runtime (handarm-kin, handarm-finger-figures).
# --version says the project's version and, known at configure time, the git commit (git describe of the
# source tree; empty outside a git checkout), which run.json records too (below).
find_package(Git QUIET)
set(HANDARM_VERSION_TEXT ${PROJECT_VERSION})
set(HANDARM_GIT_DESCRIBE "")
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --tags --dirty WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE git_description OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE git_result
                  ERROR_QUIET)
  if(git_result EQUAL 0 AND git_description)
    set(HANDARM_VERSION_TEXT "${PROJECT_VERSION} (git ${git_description})")
    set(HANDARM_GIT_DESCRIBE "${git_description}")
  endif()
endif()
configure_file(handarm/runtime/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/handarm/runtime/version.hpp @ONLY)
add_library(handarm_command_line INTERFACE)
target_include_directories(handarm_command_line INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib
                                                          ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(handarm_command_line INTERFACE CLI11::CLI11)

# The versions a run records in run.json: the project's, the git description above, and ODE's from pkg-config
# (LCM's and Eigen's come from their headers).
configure_file(handarm/runtime/build_versions.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/handarm/runtime/build_versions.hpp
               @ONLY)
target_include_directories(handarm_runtime PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(handarm_runtime PRIVATE nlohmann_json::nlohmann_json)

# handarm-run view's web assets, built into the program so that it needs no files beside it: the page
# (handarm/view/web) and three.js with the examples it uses from Debian's libjs-three (tools/setup.sh).
find_path(HANDARM_THREE_DIR three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH)
if(NOT HANDARM_THREE_DIR)
  message(FATAL_ERROR "three.js not found in /usr/share/javascript/three: install libjs-three (tools/setup.sh)")
endif()
set(view_web ${CMAKE_CURRENT_SOURCE_DIR}/handarm/view/web)
set(view_assets
    kViewHtml=${view_web}/view.html kViewJs=${view_web}/view.js kViewCss=${view_web}/view.css
    kThreeJs=${HANDARM_THREE_DIR}/three.min.js
    kOrbitControlsJs=${HANDARM_THREE_DIR}/examples/js/controls/OrbitControls.js
    kStlLoaderJs=${HANDARM_THREE_DIR}/examples/js/loaders/STLLoader.js
    kColladaLoaderJs=${HANDARM_THREE_DIR}/examples/js/loaders/ColladaLoader.js
    kObjLoaderJs=${HANDARM_THREE_DIR}/examples/js/loaders/OBJLoader.js)
set(view_files ${view_assets})
list(TRANSFORM view_files REPLACE "^[^=]+=" "")
list(JOIN view_assets "|" view_assets_text)
set(view_assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/handarm/runtime/view_assets.cpp)
add_custom_command(
  OUTPUT ${view_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${view_assets_cpp} -DHEADER=handarm/runtime/view_assets.hpp
          -DNAMESPACE=handarm::runtime "-DNAMES_AND_FILES=${view_assets_text}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${view_files} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding handarm-run view's web assets"
  VERBATIM)
# The live view's server: Debian's cpp-httplib (libcpp-httplib-dev), a shared library there.
target_link_libraries(handarm_runtime PRIVATE PkgConfig::HTTPLIB)
# Each asset is one string literal, longer than the 65536 characters ISO C++ promises to support.
set_source_files_properties(${view_assets_cpp} PROPERTIES COMPILE_OPTIONS -Wno-overlength-strings)
