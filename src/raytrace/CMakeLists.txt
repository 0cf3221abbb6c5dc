# Ray tracing on Embree 3 (DESIGN §2, §5): the Embree scene wrapper, ray-traced hard and soft
# shadows (the ground truth), primary rays. Embree stays private: no public header
# includes it.
add_library(lucerna_raytrace STATIC embree_scene.cpp shadow_rays.cpp primary_hits.cpp)
target_include_directories(lucerna_raytrace PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lucerna_raytrace PUBLIC lucerna_shading lucerna_scene lucerna_core
                      PRIVATE embree TBB::tbb)
# No FMA contraction in the ray set-up: the scalar and 16-lane shadow rays must round alike, so
# that packets and single rays give the same answers (shadow_rays.cpp).
set_source_files_properties(shadow_rays.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
