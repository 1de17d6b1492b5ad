find_package(benchmark REQUIRED)
add_executable(mot3d_bench geometry_bench.cpp assign_bench.cpp track_bench.cpp eval_bench.cpp pipeline_bench.cpp
                           render_bench.cpp nuscenes_bench.cpp)
target_link_libraries(mot3d_bench PRIVATE mot3d fmt::fmt benchmark::benchmark benchmark::benchmark_main mot3d_warnings)
target_compile_definitions(mot3d_bench PRIVATE MOT3D_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

# Tracking cost against scene size: a table and the README's two scale plots (a script, not a test).
add_executable(mot3d_scale_plot scale_plot.cpp)
target_link_libraries(mot3d_scale_plot PRIVATE mot3d fmt::fmt mot3d_warnings)
