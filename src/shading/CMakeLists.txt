# The illumination model (DESIGN §4): the lecture's equation for scalar and SIMD lanes, light
# preparation, fast pow.
add_library(lucerna_shading STATIC illumination.cpp texture_sampler.cpp)
target_include_directories(lucerna_shading PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lucerna_shading PUBLIC lucerna_scene lucerna_simd)
