add_library(lucerna_raster STATIC framebuffer.cpp geometry.cpp vertex_transform.cpp vertex_stage.cpp)
target_include_directories(lucerna_raster PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lucerna_raster PUBLIC lucerna_scene lucerna_core)
