add_library(lucerna_io STATIC
  image_io.cpp scene_loader.cpp toml_scene.cpp gltf_loader.cpp gltf_container.cpp
  obj_loader.cpp loader_util.cpp settings_json.cpp scene_writer.cpp)
target_include_directories(lucerna_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lucerna_io PUBLIC lucerna_scene nlohmann_json::nlohmann_json
  PRIVATE TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader tomlplusplus::tomlplusplus
          PkgConfig::STB OpenEXR::OpenEXR)
