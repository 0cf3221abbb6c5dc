add_executable(lucerna_microbench raster_bench.cpp)
target_link_libraries(lucerna_microbench PRIVATE lucerna_raster benchmark::benchmark)

# The illumination kernel: pixel-light evaluations per second (src/shading).
add_executable(lucerna_shading_bench shading_bench.cpp)
target_link_libraries(lucerna_shading_bench PRIVATE lucerna_shading lucerna_core benchmark::benchmark)
