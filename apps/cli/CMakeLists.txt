add_executable(lucerna main.cpp settings_options.cpp option_checks.cpp bench.cpp timed_frames.cpp
               bench_pipelines.cpp bench_shadows.cpp bench_raytrace.cpp chart.cpp progress.cpp scene_commands.cpp)
target_compile_definitions(lucerna PRIVATE LUCERNA_VERSION="${PROJECT_VERSION}"
                           LUCERNA_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
# The git commit of the sources, refreshed at every build (build_info.cmake).
set(build_info ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.h)
add_custom_target(lucerna_build_info
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${build_info}
                          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
                  BYPRODUCTS ${build_info} VERBATIM)
add_dependencies(lucerna lucerna_build_info)
target_include_directories(lucerna PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(lucerna PRIVATE lucerna_render lucerna_shading lucerna_io CLI11::CLI11
                      nlohmann_json::nlohmann_json PkgConfig::CAIRO)
if(LUCERNA_HAVE_VIEWER)
  target_link_libraries(lucerna PRIVATE lucerna_viewer)
  target_compile_definitions(lucerna PRIVATE LUCERNA_HAVE_VIEWER)
endif()
