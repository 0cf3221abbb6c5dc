// Loading a scene by name: `builtin:NAME`, a TOML scene file (.toml, docs/scene-format.md),
// glTF 2.0 (.gltf, .glb, with KHR_lights_punctual and cameras) or OBJ/MTL (.obj).
// Every loader validates what it read (Scene::validate) and throws Error with the file, the
// line or field, and what was expected.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "scene/render_settings.h"
#include "scene/scene.h"

namespace lucerna {

struct LoadedScene {
    Scene scene;
    // The defaults with what the scene file's [render] table sets; the CLI's explicit options
    // and presets go over them.
    RenderSettings settings;
    std::vector<std::string> warnings;  // things accepted but worth saying (ignored fields...)
};

// Dispatches on the prefix or extension.
LoadedScene loadScene(const std::string& pathOrBuiltin);

LoadedScene loadTomlScene(const std::string& path);
// Parses TOML text; `path` is used for messages and to resolve relative mesh/texture paths.
LoadedScene parseTomlScene(const std::string& text, const std::string& path);

// Appends what a mesh file holds to `scene` (meshes, materials, textures, objects placed by
// `worldFromFile`, and from glTF lights and cameras). Returns the indices of the objects added.
std::vector<int> loadGltfInto(Scene& scene, const std::string& path, const Mat4f& worldFromFile,
                              std::vector<std::string>* warnings = nullptr);
std::vector<int> loadObjInto(Scene& scene, const std::string& path, const Mat4f& worldFromFile,
                             std::vector<std::string>* warnings = nullptr);

// A whole scene from one mesh file: adds a camera framing its bounds and a headlight when the
// file has none.
LoadedScene loadMeshFileScene(const std::string& path);

}  // namespace lucerna
