# Fuzz targets for every parser. With clang and MOT3D_FUZZ_ENGINE=libfuzzer they link libFuzzer
# (-fsanitize=fuzzer); otherwise they link standalone_driver.cpp, which replays the seed corpus and a
# bounded number of seeded random mutations, so a short fuzz run is part of ctest on any compiler.
set(MOT3D_FUZZ_ENGINE "standalone" CACHE STRING "libfuzzer or standalone")

foreach(target detections kitti_tracking seqmap config_yaml nuscenes_submission nuscenes_tables kitti_calib poses
        json_pieces waymo_objects waymo_frame)
  if(MOT3D_FUZZ_ENGINE STREQUAL "libfuzzer")
    add_executable(${target}_fuzz ${target}_fuzz.cpp)
    target_compile_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
    target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target}_fuzz ${target}_fuzz.cpp standalone_driver.cpp)
  endif()
  target_link_libraries(${target}_fuzz PRIVATE mot3d mot3d_warnings)
  if(target STREQUAL "json_pieces")  # a detail of the library, and simdjson's DOM parser as its oracle
    target_link_libraries(${target}_fuzz PRIVATE simdjson::simdjson)
  endif()
  if(MOT3D_BUILD_TESTS AND NOT MOT3D_FUZZ_ENGINE STREQUAL "libfuzzer")
    add_test(NAME fuzz_${target} COMMAND ${target}_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target} --runs=20000)
  endif()
endforeach()
