#include "viewer_state.h"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <variant>

#include "core/rng.h"
#include "scene/builtin_scenes.h"
#include "scene/light_generator.h"

namespace lucerna::viewer {

namespace {

// Rodrigues' rotation of v about the unit axis k by `angle` radians.
Vec3f rotate(Vec3f v, Vec3f k, float angle) {
    const float c = std::cos(angle), s = std::sin(angle);
    return v * c + cross(k, v) * s + k * (dot(k, v) * (1.0f - c));
}

}  // namespace

ViewerState::ViewerState(LoadedScene loaded, std::string source, const RenderSettings& start)
    : settings(start), scene_(std::move(loaded.scene)), source_(std::move(source)) {
    if (scene_.cameras.empty()) scene_.cameras.push_back(Camera{});
    sceneCameras_ = int(scene_.cameras.size());
    scene_.cameras.push_back(Camera{});  // the viewer's camera, set every frame
    bounds_ = scene_.bounds();
    lightBounds_ = generatedLightBounds(source_, scene_);
    sceneLights_ = scene_.lights;
    useSceneCamera(settings.camera >= 0 ? settings.camera : scene_.activeCamera);
}

void ViewerState::useSceneCamera(int index) {
    index = std::clamp(index, 0, sceneCameras_ - 1);
    const CameraControl::Mode mode = camera.mode;
    camera.reset(scene_.cameras[size_t(index)], bounds_);
    camera.mode = mode;
}

int ViewerState::lightCount() const {
    const bool own = !(generated.enabled && generated.replaceSceneLights);
    return (own ? int(sceneLights_.size()) : 0) +
           (generated.enabled ? int(generatedLights_.size()) : 0);
}

Light& ViewerState::light(int index) {
    const bool own = !(generated.enabled && generated.replaceSceneLights);
    if (own && index < int(sceneLights_.size())) return sceneLights_[size_t(index)];
    return generatedLights_[size_t(index - (own ? int(sceneLights_.size()) : 0))];
}

void ViewerState::regenerate() {
    LightGeneratorSpec spec;
    spec.count = generated.count;
    spec.seed = generated.seed;
    spec.bounds = lightBounds_;
    spec.rangeMin = generated.rangeMin;
    spec.rangeMax = std::max(generated.rangeMin, generated.rangeMax);
    spec.intensity = generated.intensity;
    generatedLights_ = generateLights(spec);
    madeFrom_ = generated;
}

std::vector<Light> ViewerState::animatedLights() const {
    std::vector<Light> lights;
    if (!(generated.enabled && generated.replaceSceneLights)) lights = sceneLights_;
    if (generated.enabled)
        lights.insert(lights.end(), generatedLights_.begin(), generatedLights_.end());
    if (!animation.enabled || time == 0) return lights;
    const Vec3f axis = camera.camera().up;  // unit
    const Vec3f centre = bounds_.empty() ? Vec3f{0, 0, 0} : bounds_.center();
    Rng rng(animation.seed);
    for (Light& l : lights) {
        // ω in [0.4, 1] × speed, either way round.
        const float omega =
            animation.speed * rng.uniform(0.4f, 1.0f) * (rng.next() & 1 ? 1.0f : -1.0f);
        const float angle = float(std::fmod(double(omega) * time, 6.283185307179586));
        auto place = [&](Vec3f& p) { p = centre + rotate(p - centre, axis, angle); };
        std::visit(
            [&](auto& s) {
                using S = std::decay_t<decltype(s)>;
                if constexpr (std::is_same_v<S, DirectionalLight>) {
                    s.direction = rotate(s.direction, axis, angle);
                } else if constexpr (std::is_same_v<S, PointLight>) {
                    place(s.position);
                } else if constexpr (std::is_same_v<S, SpotLight>) {
                    place(s.position);
                    s.direction = rotate(s.direction, axis, angle);
                } else {
                    place(s.position);
                    s.normal = rotate(s.normal, axis, angle);
                    s.uAxis = rotate(s.uAxis, axis, angle);
                }
            },
            l.shape);
    }
    return lights;
}

const RenderSettings& ViewerState::prepareFrame() {
    if (generated.enabled && madeFrom_ != generated) regenerate();
    scene_.lights = animatedLights();
    scene_.cameras[size_t(sceneCameras_)] = camera.camera();
    frameSettings_ = settings;
    frameSettings_.camera = sceneCameras_;
    return frameSettings_;
}

SavedView ViewerState::savedView() const {
    SavedView v;
    v.scene = source_;
    v.settings = frameSettings_;
    v.settings.camera = -1;  // the saved camera replaces it
    v.camera = scene_.cameras[size_t(sceneCameras_)];
    v.lights = scene_.lights;
    v.fog = scene_.fog;
    v.ambient = scene_.ambient;
    return v;
}

}  // namespace lucerna::viewer
