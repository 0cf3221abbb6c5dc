add_executable(lucerna_microbench raster_bench.cpp)
target_link_libraries(lucerna_microbench PRIVATE lucerna_raster benchmark::benchmark)

# The illumination kernel: pixel-light evaluations per second (src/shading).
add_executable(lucerna_shading_bench shading_bench.cpp)
target_link_libraries(lucerna_shading_bench PRIVATE lucerna_shading lucerna_core benchmark::benchmark)

# Ray-traced shadows: shadow rays per second, hard and soft, on the atrium (src/raytrace).
add_executable(lucerna_raytrace_bench raytrace_bench.cpp)
# BM_WhittedPrimaryShadow times the renderer's Whitted frame against raw Embree on its rays.
target_link_libraries(lucerna_raytrace_bench PRIVATE lucerna_raytrace lucerna_render
                      benchmark::benchmark)
