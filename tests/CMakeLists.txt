find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per module keeps rebuilds small; each file tests one public header.
set(MOT3D_TEST_DATA_DEFAULT "${PROJECT_SOURCE_DIR}/../shared/data")

function(mot3d_test name)
  add_executable(${name} ${ARGN} support/test_support.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_link_libraries(${name} PRIVATE mot3d fmt::fmt nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main
                        mot3d_warnings)
  target_compile_definitions(${name} PRIVATE
    MOT3D_DEFAULT_DATA_DIR="${MOT3D_TEST_DATA_DEFAULT}"
    MOT3D_TEST_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/data"
    MOT3D_CLI_PATH="$<$<TARGET_EXISTS:mot3d_cli>:$<TARGET_FILE:mot3d_cli>>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

mot3d_test(geometry_test geometry/box3d_test.cpp geometry/overlap_test.cpp)
mot3d_test(filter_test filter/kalman_filter_test.cpp filter/motion_model_test.cpp filter/ordered_ldlt_test.cpp)
mot3d_test(assign_test assign/gated_assignment_test.cpp assign/linear_assignment_test.cpp assign/sparse_assignment_test.cpp assign/sparse_matching_test.cpp)
mot3d_test(track_test support/alloc_counter.cpp track/tracker_test.cpp track/presets_test.cpp track/tracker_config_test.cpp
           track/sparse_association_test.cpp track/tracker_extensions_test.cpp track/config_fields_test.cpp
           track/smoother_test.cpp)
mot3d_test(io_test io/detections_test.cpp io/kitti_tracking_test.cpp io/seqmap_test.cpp io/config_yaml_test.cpp
           io/atomic_file_test.cpp io/nuscenes_test.cpp io/kitti_calib_test.cpp io/json_input_test.cpp
           io/waymo_test.cpp)
# json_input_test reads a detail of the library (src/io/json_input.hpp), simdjson's types in its interface.
target_link_libraries(io_test PRIVATE simdjson::simdjson)
mot3d_test(eval_test eval/hota_test.cpp eval/nuscenes_devkit_test.cpp eval/nuscenes_protocol_test.cpp eval/waymo_tracking_test.cpp eval/kitti_eval_test.cpp eval/reference_eval_test.cpp report/eval_report_test.cpp
           report/viewer_test.cpp report/waymo_report_test.cpp)
mot3d_test(pipeline_test pipeline/track_sequences_test.cpp pipeline/nuscenes_track_test.cpp pipeline/parallel_for_test.cpp pipeline/reference_test.cpp
           sim/scenario_test.cpp sim/nuscenes_scenario_test.cpp pipeline/ego_motion_test.cpp pipeline/tune_test.cpp pipeline/tune_waymo_test.cpp
           pipeline/kitti_mot3d_test.cpp pipeline/paper_rows_test.cpp pipeline/paper_test.cpp pipeline/ab3dmot_2022_test.cpp
           pipeline/waymo_convert_test.cpp pipeline/waymo_track_test.cpp)
mot3d_test(render_test render/render_test.cpp)
if(TARGET mot3d_cli)
  mot3d_test(cli_test cli/cli_test.cpp cli/cli_contracts_test.cpp cli/cli_review_test.cpp cli/cli_waymo_test.cpp)
  add_dependencies(cli_test mot3d_cli)
endif()

# House style: every C++ source is clang-formatted (skipped when clang-format is absent).
find_program(CLANG_FORMAT_EXE clang-format)
if(CLANG_FORMAT_EXE)
  file(GLOB_RECURSE MOT3D_FORMAT_SOURCES CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/include/*.hpp ${PROJECT_SOURCE_DIR}/src/*.[ch]pp ${PROJECT_SOURCE_DIR}/apps/*.[ch]pp
       ${PROJECT_SOURCE_DIR}/tests/*.[ch]pp ${PROJECT_SOURCE_DIR}/bench/*.cpp ${PROJECT_SOURCE_DIR}/fuzz/*.cpp
       ${PROJECT_SOURCE_DIR}/python/src/*.[ch]pp)
  add_test(NAME clang_format_check COMMAND ${CLANG_FORMAT_EXE} --dry-run -Werror ${MOT3D_FORMAT_SOURCES})
endif()

# Packaging: a fresh build folder installs a package that a find_package(mot3d) consumer builds against
# (compiles the library once more; not in the sanitizer build, where it would test nothing new).
if(NOT MOT3D_SANITIZERS)
  add_test(NAME install_consumer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_SOURCE_DIR})
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 900)
endif()

# The report's frame viewer in Debian's chromium, driven by playwright-core from npm (scripts/test.sh installs
# it from tests/browser/package-lock.json). Skipped (77) without them, except under CI=true.
find_program(MOT3D_NODE node)
if(TARGET mot3d_cli AND MOT3D_NODE)
  add_test(NAME viewer_browser_test
           COMMAND ${MOT3D_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/viewer_test.mjs $<TARGET_FILE:mot3d_cli>)
  set_tests_properties(viewer_browser_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
elseif(TARGET mot3d_cli AND "$ENV{CI}" STREQUAL "true")
  message(FATAL_ERROR "node is missing: the browser test cannot run (scripts/install-deps.sh installs nodejs)")
endif()
