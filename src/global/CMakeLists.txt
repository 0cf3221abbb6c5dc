#The global methods(DESIGN : above raytrace /, shadows / and pipelines /, below render /) : Whitted
#ray tracing, distributed ray tracing and the path tracer, on the Embree scene, shading through
#the same illumination kernel as the raster pipelines.
add_library(lucerna_global STATIC
                trace_scene.cpp whitted.cpp distributed.cpp path_tracer.cpp global_renderer.cpp)
    target_include_directories(lucerna_global PUBLIC ${PROJECT_SOURCE_DIR} / src)
        target_link_libraries(
            lucerna_global PUBLIC lucerna_pipelines lucerna_shadows lucerna_raytrace lucerna_raster
                lucerna_shading lucerna_scene lucerna_core lucerna_options)
