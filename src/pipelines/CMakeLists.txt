# The many-light pipelines: one file per pipeline, and the frame machinery they share
# (the vertex stage's view of the scene, the lit fragment program, texture maps).
add_library(lucerna_pipelines STATIC pipelines.cpp forward.cpp deferred.cpp vertex_lighting.cpp
            light_culling.cpp forward_plus.cpp clustered.cpp)
target_include_directories(lucerna_pipelines PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lucerna_pipelines PUBLIC lucerna_raster lucerna_shading lucerna_scene)
