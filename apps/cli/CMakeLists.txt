add_executable(lucerna main.cpp settings_options.cpp option_checks.cpp bench.cpp timed_frames.cpp
               bench_pipelines.cpp bench_shadows.cpp chart.cpp)
target_compile_definitions(lucerna PRIVATE LUCERNA_VERSION="${PROJECT_VERSION}")
target_link_libraries(lucerna PRIVATE lucerna_render lucerna_shading lucerna_io CLI11::CLI11
                      nlohmann_json::nlohmann_json)
if(LUCERNA_HAVE_VIEWER)
  target_link_libraries(lucerna PRIVATE lucerna_viewer)
  target_compile_definitions(lucerna PRIVATE LUCERNA_HAVE_VIEWER)
endif()
