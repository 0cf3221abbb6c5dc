// What the viewer shows, without the window: the scene as loaded, the render settings the
// controls edit, the lights (the scene's own, editable, and generated ones), their animation,
// and the camera control. Each frame `prepareFrame` turns this into the scene and settings the
// Renderer draws; `savedView` records exactly that for a screenshot's JSON, which
// `lucerna render --settings` reproduces.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "camera_control.h"
#include "io/scene_loader.h"
#include "io/settings_json.h"

namespace lucerna::viewer {

// Many point lights at seeded positions (scene/light_generator.h), as `lucerna bench
// pipelines` places them: in the atrium's hall, or in the scene's bounds for other scenes.
struct GeneratedLights {
    bool enabled = false;
    bool replaceSceneLights = true;  // the generated lights alone (the benchmark's setting)
    int count = 256;
    float rangeMin = 1.0f, rangeMax = 2.0f;  // small: 1–2, large: 35–40 (world units)
    float intensity = 1.0f;
    uint64_t seed = 2012;
    bool operator==(const GeneratedLights&) const = default;
};

// Every light with a position circles the up axis through the scene's centre, each at its own
// seeded angular speed and direction (directional lights turn their direction the same way),
// so dynamic lighting and moving shadows can be seen. Angle = ω_i · time.
struct LightAnimation {
    bool enabled = false;
    float speed = 0.5f;  // radians per second of the fastest light
    uint64_t seed = 7;
};

class ViewerState {
public:
    // `source` is the loadScene() argument (recorded in saved views); `settings` the starting
    // render settings (the scene's [render] defaults and the command line already applied).
    ViewerState(LoadedScene loaded, std::string source, const RenderSettings& settings);

    RenderSettings settings;
    GeneratedLights generated;
    LightAnimation animation;
    CameraControl camera;
    double time = 0;  // the animation clock, seconds

    // The scene's cameras as loaded (the viewer's own camera is added after them).
    int sceneCameraCount() const { return sceneCameras_; }
    const Camera& sceneCamera(int index) const { return scene_.cameras[size_t(index)]; }
    // Puts the control at scene camera `index` (clamped), the lens and planes included.
    void useSceneCamera(int index);

    // The lights as listed in the controls: the scene's own (unless replaced), then the
    // generated ones. Edits go to these; the animation moves copies of them.
    int lightCount() const;
    Light& light(int index);
    // Regenerates the generated lights (also done by prepareFrame when `generated` changed).
    void regenerate();

    // Builds the frame's scene and settings: current lights (animated at `time`), the control's
    // camera. Returns the settings to render with (camera pointing at the viewer's camera).
    const RenderSettings& prepareFrame();
    const Scene& scene() const { return scene_; }
    Fog& fog() { return scene_.fog; }  // edited in place by the controls
    Color3f& ambient() { return scene_.ambient; }
    const std::string& source() const { return source_; }
    Bounds3f bounds() const { return bounds_; }
    // What the last prepareFrame rendered, for a screenshot's JSON.
    SavedView savedView() const;

private:
    std::vector<Light> animatedLights() const;
    Scene scene_;
    std::string source_;
    int sceneCameras_ = 0;
    Bounds3f bounds_, lightBounds_;
    std::vector<Light> sceneLights_, generatedLights_;
    std::optional<GeneratedLights> madeFrom_;  // what generatedLights_ was made from, if any
    RenderSettings frameSettings_;
};

}  // namespace lucerna::viewer
