add_library(lucerna_render STATIC renderer.cpp debug_views.cpp legend.cpp memory_estimate.cpp)
target_include_directories(lucerna_render PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lucerna_render PUBLIC lucerna_global lucerna_pipelines lucerna_shadows lucerna_raster lucerna_shading lucerna_scene
                      PRIVATE PkgConfig::CAIRO)
