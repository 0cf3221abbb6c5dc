# Shadow techniques (DESIGN §2): one file per technique. shadow_map.cpp: shadow maps
# with PCF and PCSS; raytraced.cpp: Embree shadow rays behind the same ShadowProvider interface.
add_library(lucerna_shadows STATIC shadow_map.cpp raytraced.cpp screen_shadows.cpp
            irregular_zbuffer.cpp shadow_volumes.cpp planar_shadows.cpp shadows.cpp)
target_include_directories(lucerna_shadows PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lucerna_shadows PUBLIC lucerna_raster lucerna_shading lucerna_raytrace
                      lucerna_scene lucerna_core lucerna_options)
