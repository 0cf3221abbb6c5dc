add_library(lucerna_scene STATIC
  mesh.cpp camera.cpp scene.cpp debug_view.cpp render_settings.cpp
  primitives.cpp light_generator.cpp builtin_scenes.cpp scene_builder.cpp)
target_include_directories(lucerna_scene PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lucerna_scene PUBLIC lucerna_core)
