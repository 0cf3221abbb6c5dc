add_library(lucerna_render STATIC renderer.cpp)
target_include_directories(lucerna_render PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lucerna_render PUBLIC lucerna_raster lucerna_shading lucerna_scene)
