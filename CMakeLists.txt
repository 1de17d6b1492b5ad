cmake_minimum_required(VERSION 3.20)
project(mot3d VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Real-time 3D multi-object tracking (AB3DMOT) and 3D MOT evaluation")

set(MOT3D_MASTER_PROJECT OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(MOT3D_MASTER_PROJECT ON)
endif()

option(MOT3D_BUILD_APPS "Build the mot3d command-line tool" ${MOT3D_MASTER_PROJECT})
option(MOT3D_BUILD_TESTS "Build the GoogleTest suite" ${MOT3D_MASTER_PROJECT})
option(MOT3D_BUILD_BENCH "Build the Google Benchmark suite" ${MOT3D_MASTER_PROJECT})
option(MOT3D_BUILD_PYTHON "Build the Python module (pybind11, Debian's /usr/bin/python3)" ${MOT3D_MASTER_PROJECT})
option(MOT3D_BUILD_FUZZ "Build the parsers' fuzz targets (a short run of each joins ctest)" ${MOT3D_MASTER_PROJECT})
option(MOT3D_SANITIZERS "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MOT3D_WERROR "Treat compiler warnings as errors" OFF)

# Before any target uses CMAKE_INSTALL_INCLUDEDIR & co.: on a first configure they are unset until this runs,
# and the exported target would carry no include directory.
include(GNUInstallDirs)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(simdjson 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)

# Warnings and sanitizers for everything this project builds (not for consumers).
add_library(mot3d_warnings INTERFACE)
target_compile_options(mot3d_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${MOT3D_WERROR}>:-Werror>)
if(MOT3D_SANITIZERS)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- the library ------------------------------------------------------------------------------------
add_library(mot3d
  src/geometry/bev_grid.cpp
  src/geometry/box3d.cpp
  src/geometry/overlap.cpp
  src/assign/linear_assignment.cpp
  src/assign/gated_assignment.cpp
  src/assign/search_support.cpp
  src/assign/sparse_assignment.cpp
  src/assign/sparse_matching.cpp
  src/track/tracker_config.cpp
  src/track/config_fields.cpp
  src/track/presets.cpp
  src/track/prefilter.cpp
  src/track/motion.cpp
  src/track/affinity.cpp
  src/track/far_affinities.cpp
  src/track/association.cpp
  src/track/life_cycle.cpp
  src/track/tracker.cpp
  src/track/smoother.cpp
  src/io/parse_error.cpp
  src/io/poses.cpp
  src/io/text_reader.cpp
  src/io/detections.cpp
  src/io/kitti_tracking.cpp
  src/io/seqmap.cpp
  src/io/atomic_file.cpp
  src/io/config_yaml.cpp
  src/io/kitti_calib.cpp
  src/io/json_input.cpp
  src/io/nuscenes.cpp
  src/io/nuscenes_splits.cpp
  src/pipeline/track_sequences.cpp
  src/pipeline/tune.cpp
  src/pipeline/kitti_subset.cpp
  src/pipeline/paper.cpp
  src/pipeline/track_run.cpp
  src/pipeline/nuscenes_track.cpp
  src/pipeline/nuscenes_eval.cpp
  src/sim/scenario.cpp
  src/sim/nuscenes_scenario.cpp
  src/eval/eval_class.cpp
  src/eval/kitti_eval.cpp
  src/eval/matched_sequence.cpp
  src/eval/hota.cpp
  src/eval/identity.cpp
  src/eval/clear_mot.cpp
  src/eval/metric_families.cpp
  src/eval/evaluation.cpp
  src/eval/nuscenes_protocol.cpp
  src/eval/nuscenes_devkit.cpp
  src/pipeline/evaluate_folders.cpp
  src/pipeline/eval_run.cpp
  src/report/eval_report.cpp
  src/report/plot.cpp
  src/report/viewer.cpp
  src/render/projection.cpp
  src/render/canvas.cpp
  src/render/draw.cpp
  src/render/video.cpp
  src/pipeline/render_run.cpp
)
add_library(mot3d::mot3d ALIAS mot3d)
# The viewer page is written as an HTML file and compiled in as a string.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/src/report/viewer_page.html MOT3D_VIEWER_HTML)
configure_file(src/report/viewer_page.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/viewer_page.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS src/report/viewer_page.html)
target_include_directories(mot3d PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_features(mot3d PUBLIC cxx_std_20)
set_target_properties(mot3d PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
target_include_directories(mot3d PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mot3d PUBLIC Eigen3::Eigen PRIVATE fmt::fmt yaml-cpp Threads::Threads
                      nlohmann_json::nlohmann_json simdjson::simdjson PkgConfig::CAIRO PkgConfig::PNG $<BUILD_INTERFACE:mot3d_warnings>)

# ---- the CLI ----------------------------------------------------------------------------------------
if(MOT3D_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  add_executable(mot3d_cli
    apps/mot3d/main.cpp
    apps/mot3d/track_command.cpp
    apps/mot3d/simulate_command.cpp
    apps/mot3d/demo_command.cpp
    apps/mot3d/presets_command.cpp
    apps/mot3d/eval_command.cpp
    apps/mot3d/render_command.cpp
    apps/mot3d/tune_command.cpp
    apps/mot3d/paper_command.cpp)
  set_target_properties(mot3d_cli PROPERTIES OUTPUT_NAME mot3d RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  target_link_libraries(mot3d_cli PRIVATE mot3d fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json
                        mot3d_warnings)
endif()

# ---- tests and benchmarks ---------------------------------------------------------------------------
if(MOT3D_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MOT3D_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MOT3D_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(MOT3D_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# ---- install: find_package(mot3d) then mot3d::mot3d -------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS mot3d EXPORT mot3dTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/mot3d DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(MOT3D_BUILD_APPS)
  install(TARGETS mot3d_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(EXPORT mot3dTargets NAMESPACE mot3d:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mot3d)
configure_package_config_file(cmake/mot3dConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/mot3dConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mot3d)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mot3dConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mot3dConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/mot3dConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mot3d)
