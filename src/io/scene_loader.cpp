// Scene loading by name: `builtin:NAME`, a TOML scene (.toml), or a mesh file (.gltf, .glb,
// .obj) taken as a whole scene. A mesh file that brings no camera gets one framing its bounds;
// one that brings no light gets a white directional light from over the camera's shoulder, so
// that `lucerna render model.obj` shows something sensible with no scene file.
#include "io/scene_loader.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "io/loader_util.h"
#include "scene/builtin_scenes.h"

namespace lucerna {

LoadedScene loadScene(const std::string& pathOrBuiltin) {
    constexpr std::string_view kBuiltin = "builtin:";
    if (pathOrBuiltin.starts_with(kBuiltin)) {
        const std::string name = pathOrBuiltin.substr(kBuiltin.size());
        LoadedScene loaded;
        loaded.scene = makeBuiltinScene(name);
        loaded.settings = builtinSceneSettings(name);
        return loaded;
    }
    const std::string ext = loader::lowerExtension(pathOrBuiltin);
    if (ext == ".toml") return loadTomlScene(pathOrBuiltin);
    if (ext == ".gltf" || ext == ".glb" || ext == ".obj") return loadMeshFileScene(pathOrBuiltin);
    fail(
        "{}: unrecognised scene{}, expected builtin:NAME (NAME one of: {}), a TOML scene file "
        "(.toml), a glTF 2.0 file (.gltf, .glb) or an OBJ file (.obj)",
        pathOrBuiltin, ext.empty() ? " (no file extension)" : " extension '" + ext + "'",
        loader::joinNames(builtinSceneNames()));
}

namespace {

// Frames `bounds` with a 45° perspective camera looking at its centre from the front, a little
// above and to the right, far enough that the bounding sphere fits the vertical field of view.
Camera framingCamera(const Bounds3f& bounds) {
    Camera camera;
    camera.name = "framing";
    const Vec3f center = bounds.center();
    float radius = 0.5f * length(bounds.extent());
    if (!(radius > 0) || !std::isfinite(radius)) radius = 1.0f;
    const float halfFov = radians(camera.fovYDeg * 0.5f);
    const float distance = 1.1f * radius / std::sin(halfFov);
    const Vec3f direction = normalize(Vec3f{0.5f, 0.4f, 1.0f});
    camera.eye = center + direction * distance;
    camera.target = center;
    camera.up = {0, 1, 0};
    camera.zNear = std::max(distance - 1.5f * radius, 0.01f * distance);
    camera.zFar = distance + 1.5f * radius;
    return camera;
}

// A white directional light shining from behind the camera, above it and to its right.
Light shoulderLight(const Camera& camera) {
    const Vec3f forward = normalize(camera.target - camera.eye);
    const Vec3f right = normalize(cross(forward, camera.up));
    const Vec3f up = cross(right, forward);
    Light light;
    light.name = "headlight";
    light.shape = DirectionalLight{normalize(forward - up * 0.5f - right * 0.3f)};
    light.setColor(Color3f{1.0f});
    return light;
}

}  // namespace

LoadedScene loadMeshFileScene(const std::string& path) {
    LoadedScene loaded;
    Scene& scene = loaded.scene;
    scene.name = loader::fileStem(path);
    loader::loadMeshFileInto(scene, path, Mat4f::identity(), &loaded.warnings);
    if (scene.objects.empty() || scene.triangleCount() == 0) {
        // The warnings (a skipped primitive mode, ...) may say why: they go with the error.
        Error error(fmt::format("{}: contains no triangles to render", path));
        error.warnings = std::move(loaded.warnings);
        throw error;
    }
    if (scene.cameras.empty()) {
        scene.cameras.push_back(framingCamera(scene.bounds()));
        scene.activeCamera = 0;
    }
    if (scene.lights.empty())
        scene.lights.push_back(shoulderLight(scene.cameras[size_t(scene.activeCamera)]));
    try {
        scene.validate();
    } catch (const Error& e) {
        fail("{}: {}", path, e.what());
    }
    return loaded;
}

}  // namespace lucerna
