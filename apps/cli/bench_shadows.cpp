// `lucerna bench shadows`: each shadow technique per light on the atrium at 1280×720,
// Phong shading, forward pipeline: the median time of the `shadows` pass (building the maps or
// the BVH) and of the whole frame over repeated frames, with one light in the scene at a time,
// and the mismatch of the technique's shadow mask against the ray-traced mask (the share of
// pixels whose visibility differs by more than ½). The first frame of each run is a warm-up:
// buffers are reused from frame to frame, as in an interactive loop.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "bench.h"
#include "core/error.h"
#include "core/statistics.h"
#include "io/image_io.h"
#include "io/scene_loader.h"
#include "progress.h"
#include "render/renderer.h"
#include "timed_frames.h"

using namespace lucerna;

int benchShadows(const BenchOptions& o, int width, int height) {
    if (o.frames < 1) fail("--frames must be >= 1, got {}", o.frames);
    LoadedScene loaded = loadScene(o.scenes.empty() ? "builtin:atrium" : o.scenes.front());
    const Scene& base = loaded.scene;
    const int lightCount = std::min<int>(int(base.lights.size()), o.lightsToTest);
    Renderer renderer(o.threads.empty() ? 0 : o.threads.front());
    std::vector<ShadowTechnique> techniques;
    for (const std::string& t :
         o.techniques.empty() ? std::vector<std::string>{"map", "raytraced"} : o.techniques)
        techniques.push_back(parseEnum<ShadowTechnique>(t));

    nlohmann::ordered_json results = nlohmann::ordered_json::array();
    fmt::print("{:<10} {:>5} {:<10} {:>11} {:>10} {:>10}\n", "technique", "light", "kind",
               "shadows ms", "frame ms", "mismatch");
    std::fflush(stdout);
    cli::Progress progress("shadows", lightCount * int(techniques.size()));
    for (int li = 0; li < lightCount; ++li) {
        progress.begin(fmt::format("light {} reference mask", li));
        Scene scene = base;
        scene.lights = {base.lights[size_t(li)]};
        scene.lights[0].castsShadows = true;
        RenderSettings settings;
        settings.width = width;
        settings.height = height;
        settings.shadowOptions.debugLight = 0;
        // The reference mask: one shadow ray per pixel.
        settings.view = DebugView::ShadowMask;
        settings.shadows = ShadowTechnique::RayTraced;
        const Image reference = renderer.render(scene, settings).image;
        const char* kind = std::visit(
            [](const auto& s) -> const char* {
                using T = std::decay_t<decltype(s)>;
                if constexpr (std::is_same_v<T, DirectionalLight>)
                    return "directional";
                else if constexpr (std::is_same_v<T, PointLight>)
                    return "point";
                else if constexpr (std::is_same_v<T, SpotLight>)
                    return "spot";
                else
                    return "area";
            },
            scene.lights[0].shape);
        for (ShadowTechnique t : techniques) {
            progress.begin(fmt::format("{} light {}", toString(t), li));
            settings.shadows = t;
            settings.view = DebugView::ShadowMask;
            const Image mask = renderer.render(scene, settings).image;
            size_t differ = 0, covered = 0;
            for (size_t i = 0; i < mask.pixels().size(); ++i) {
                ++covered;
                differ += std::fabs(mask.pixels()[i].x - reference.pixels()[i].x) > 0.5f;
            }
            settings.view = DebugView::Shaded;
            const TimedFrames timed = timeFrames(renderer, scene, settings, o.frames);
            std::vector<double> shadowMs;
            for (const auto& [name, samples] : timed.passes.samples)
                if (name == "shadows") shadowMs = samples;
            const std::vector<double>& frameMs = timed.frameMs;
            const double mismatch = covered ? double(differ) / double(covered) : 0.0;
            progress.clear();
            fmt::print("{:<10} {:>5} {:<10} {:>11.2f} {:>10.2f} {:>9.3f}%\n", toString(t), li, kind,
                       median(shadowMs), median(frameMs), 100.0 * mismatch);
            std::fflush(stdout);
            nlohmann::ordered_json j;
            j["technique"] = toString(t);
            j["light"] = li;
            j["kind"] = kind;
            j["width"] = width;
            j["height"] = height;
            j["map_size"] = settings.shadowOptions.mapSize;
            j["shadows_ms"] = median(shadowMs);
            j["frame_ms"] = median(frameMs);
            j["mismatch"] = mismatch;
            results.push_back(j);
            // The results so far, after each one: an interrupted run keeps them.
            if (!o.json.empty()) writeFileAtomic(o.json, results.dump(2) + "\n");
            progress.done();
        }
    }
    return 0;
}
