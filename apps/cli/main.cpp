// The `lucerna` command line (conventions of pbrt and Mitsuba): render, bench, info.
// Exit codes: 0 success, 1 runtime error (bad scene file, failed write), 2 usage error.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <nlohmann/json.hpp>

#include "bench.h"
#include "core/error.h"
#include "core/parallel.h"
#include "io/image_io.h"
#include "io/scene_loader.h"
#include "render/renderer.h"
#include "shading/fog.h"
#include "simd/simd.h"
#ifdef LUCERNA_HAVE_VIEWER
#include "viewer.h"
#endif

using namespace lucerna;

namespace {

constexpr int kUsageError = 2;
constexpr int kRuntimeError = 1;

// "1280x720" → (1280, 720); throws CLI::ValidationError for anything else.
std::pair<int, int> parseSize(const std::string& text) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X'))
        throw CLI::ValidationError("--size", "expected WIDTHxHEIGHT, e.g. 1280x720, got '" + text + "'");
    if (w <= 0 || h <= 0 || w > RenderSettings::kMaxDimension || h > RenderSettings::kMaxDimension)
        throw CLI::ValidationError("--size", fmt::format("each side must be in 1..{}, got {}x{}",
                                                         RenderSettings::kMaxDimension, w, h));
    return {w, h};
}

Encoding parseEncoding(const std::string& name) {
    if (name == "srgb") return Encoding::Srgb;
    if (name == "linear") return Encoding::Linear;
    throw CLI::ValidationError("--encoding", "expected srgb or linear, got '" + name + "'");
}

nlohmann::ordered_json statsJson(const FrameStats& s, const RenderSettings& settings,
                                 const std::string& scene) {
    nlohmann::ordered_json j;
    j["scene"] = scene;
    j["width"] = settings.width;
    j["height"] = settings.height;
    j["view"] = toString(settings.view);
    j["shading"] = toString(settings.shading);
    j["specular"] = toString(settings.specular);
    j["tonemap"] = toString(settings.toneMap);
    j["pipeline"] = toString(settings.pipeline);
    j["shadows"] = toString(settings.shadows);
    j["texture_filter"] = toString(settings.textureFilter);
    j["exposure"] = settings.exposure;
    j["frame_ms"] = s.frameMs;
    nlohmann::ordered_json passes = nlohmann::ordered_json::object();
    for (const auto& [name, ms] : s.passes) passes[name] = ms;
    j["passes"] = passes;
    j["triangles_in"] = s.trianglesIn;
    j["triangles_rasterized"] = s.trianglesRasterized;
    j["objects_culled"] = s.objectsCulled;
    j["triangles_culled"] = s.trianglesCulled;
    j["pixels"] = s.pixels;
    j["fragments"] = s.fragments;
    j["non_finite_values"] = s.nonFiniteValues;
    j["shadow_fallback_lanes"] = s.shadowFallbackLanes;
    nlohmann::ordered_json memory = nlohmann::ordered_json::object();
    for (const auto& [name, bytes] : s.memory) memory[name] = bytes;
    j["memory_bytes"] = memory;
    if (!s.lightListCell.empty()) {
        j["light_lists"] = {{"cell", s.lightListCell}, {"cells", s.lightListCells},
                            {"mean_lights", s.lightsPerCellMean}, {"max_lights", s.lightsPerCellMax}};
    }
    j["threads"] = s.threads;
    return j;
}

struct RenderOptions {
    std::string scene = "builtin:demo";
    std::string output = "render.png";
    std::string size, view, encoding, stats, shading, specular, toneMap, fogDistance, preset,
        textureFilter, pipeline, shadows, shadowBias, softShadows;
    bool depthPrepass = false, frontToBack = false, allLights = false, noPcss = false;
    bool rasterizeTwice = false;
    std::optional<int> shadowMapSize, pcf, areaSamples, shadowLight, multiMapSize;
    std::optional<float> exposure;
    int threads = 0;
    int camera = -1;
    std::string settingsFile;  // render: a viewer screenshot's JSON (--settings)
    bool sceneGiven = false;   // the positional SCENE was on the command line
};

// The options of render and view, checked, with the scene they name loaded. Returns the exit
// code of a usage error, or 0 with `settings` and `loaded` filled: the scene file's [render]
// defaults (or a saved view), then the preset, then the explicit options; `source` is what the
// scene was loaded from (the saved view's scene unless one was named).
int settingsFromOptions(const RenderOptions& o, CLI::App& app, const char* command,
                        RenderSettings& settings, LoadedScene& loaded, std::string& source) {
    // Options are validated before any work, so a usage error never loads a scene.
    std::optional<std::pair<int, int>> size;
    std::optional<DebugView> view;
    std::optional<Encoding> encoding;
    std::optional<ShadingMode> shading;
    std::optional<SpecularModel> specular;
    std::optional<ToneMap> toneMap;
    std::optional<TextureFilter> textureFilter;
    std::optional<PipelineKind> pipeline;
    std::optional<Fog::Distance> fogDistance;
    std::optional<ShadowTechnique> shadows;
    std::optional<std::array<float, 3>> shadowBias;
    Preset preset = Preset::None;
    try {
        if (!o.preset.empty()) preset = parsePreset(o.preset);
        if (!o.size.empty()) size = parseSize(o.size);
        if (!o.view.empty()) view = parseDebugView(o.view);
        if (!o.encoding.empty()) encoding = parseEncoding(o.encoding);
        if (!o.shading.empty()) shading = parseShadingMode(o.shading);
        if (!o.specular.empty()) specular = parseSpecularModel(o.specular);
        if (!o.toneMap.empty()) toneMap = parseToneMap(o.toneMap);
        if (!o.textureFilter.empty()) textureFilter = parseTextureFilter(o.textureFilter);
        if (!o.pipeline.empty()) pipeline = parsePipeline(o.pipeline);
        if (!o.fogDistance.empty()) fogDistance = shading::parseFogDistance(o.fogDistance);
        if (!o.shadows.empty()) shadows = parseShadowTechnique(o.shadows);
        if (!o.shadowBias.empty()) {
            std::array<float, 3> b{};
            char c1 = 0, c2 = 0, rest = 0;
            if (std::sscanf(o.shadowBias.c_str(), "%f%c%f%c%f%c", &b[0], &c1, &b[1], &c2, &b[2],
                            &rest) != 5 ||
                c1 != ',' || c2 != ',')
                throw CLI::ValidationError("--shadow-bias", "expected CONSTANT,SLOPE,NORMAL "
                                                            "in texels, got '" + o.shadowBias + "'");
            shadowBias = b;
        }
        if (!o.softShadows.empty() && o.softShadows != "pcss" && o.softShadows != "multimap" &&
            o.softShadows != "hard")
            throw CLI::ValidationError("--soft-shadows", "expected pcss, multimap or hard, got '" +
                                                             o.softShadows + "'");
        if (!o.stats.empty() && o.stats != "json")
            throw CLI::ValidationError("--stats", "expected json, got '" + o.stats + "'");
        if (o.threads < 0) throw CLI::ValidationError("--threads", "must be >= 0");
    } catch (const CLI::Error& e) {
        app.exit(e);  // prints the message in CLI11's format
        return kUsageError;
    } catch (const Error& e) {
        fmt::print(stderr, "lucerna {}: {}\n", command, e.what());
        return kUsageError;
    }

    if (!o.settingsFile.empty()) {
        // A saved view: its scene (unless one is named), settings, camera, lights and fog.
        const SavedView saved = loadSavedView(o.settingsFile);
        source = o.sceneGiven ? o.scene : saved.scene;
        loaded = loadScene(source);
        applySavedView(saved, loaded.scene, settings);
    } else {
        source = o.scene;
        loaded = loadScene(source);
        loaded.render.applyTo(settings);
    }
    for (const std::string& w : loaded.warnings) fmt::print(stderr, "warning: {}\n", w);
    applyPreset(preset, settings);  // over the scene's defaults, under the explicit options
    if (size) std::tie(settings.width, settings.height) = *size;
    if (view) settings.view = *view;
    if (encoding) settings.encoding = *encoding;
    if (shading) settings.shading = *shading;
    if (specular) settings.specular = *specular;
    if (toneMap) settings.toneMap = *toneMap;
    if (textureFilter) settings.textureFilter = *textureFilter;
    if (pipeline) settings.pipeline = *pipeline;
    if (o.depthPrepass) settings.forward.depthPrepass = true;
    if (o.rasterizeTwice) settings.rasterizeTwice = true;
    if (o.frontToBack) settings.forward.sortFrontToBack = true;
    if (o.allLights) settings.forward.cullLightsPerObject = false;
    if (o.exposure) settings.exposure = *o.exposure;
    if (fogDistance) settings.fogDistance = *fogDistance;
    if (shadows) settings.shadows = *shadows;
    ShadowOptions& so = settings.shadowOptions;
    if (o.shadowMapSize) so.mapSize = *o.shadowMapSize;
    if (o.pcf) so.pcf = *o.pcf;
    if (o.areaSamples) so.areaSamples = *o.areaSamples;
    if (o.shadowLight) so.debugLight = *o.shadowLight;
    if (o.noPcss || o.softShadows == "hard") so.soft = false, so.multiMap = false;
    if (o.softShadows == "pcss") so.soft = true, so.multiMap = false;
    if (o.softShadows == "multimap") so.multiMap = true;
    if (o.multiMapSize) so.multiMapSize = *o.multiMapSize;
    if (shadowBias) std::tie(so.constantBias, so.slopeBias, so.normalBias) =
        std::tuple((*shadowBias)[0], (*shadowBias)[1], (*shadowBias)[2]);
    if (o.threads > 0 || o.settingsFile.empty()) settings.threads = o.threads;
    if (o.camera >= 0) settings.camera = o.camera;
    try {
        settings.validate();  // combinations of options (a view its pipeline lacks, ...)
    } catch (const Error& e) {
        fmt::print(stderr, "lucerna {}: {}\n", command, e.what());
        return kUsageError;
    }
    return 0;
}

int runRender(const RenderOptions& o, CLI::App& app) {
    RenderSettings settings;
    LoadedScene loaded;
    std::string source;
    if (int code = settingsFromOptions(o, app, "render", settings, loaded, source)) return code;
    Renderer renderer(settings.threads);
    Frame frame = renderer.render(loaded.scene, settings);
    if (frame.stats.nonFiniteValues > 0)
        fmt::print(stderr, "warning: {} pixel values were NaN or infinite and were written as 0\n",
                   frame.stats.nonFiniteValues);
    writeImage(o.output, frame.image, frame.encoding);
    if (o.stats == "json")
        fmt::print("{}\n", statsJson(frame.stats, settings, loaded.scene.name).dump());
    else
        fmt::print(stderr, "wrote {} ({}x{}, {:.2f} ms)\n", o.output, settings.width,
                   settings.height, frame.stats.frameMs);
    return 0;
}

// `lucerna view`'s own options (the frame's are RenderOptions).
struct ViewOptions {
    std::string window, stats, screenshot, screenshotDir = ".", lightRange = "small";
    int frames = 0, lights = 0;
    uint64_t lightSeed = 2012;
    float lightIntensity = 1.0f, scale = 1.0f, animateSpeed = 0.5f;
    std::string panels = "all";
    bool keepSceneLights = false, animate = false, fly = false, vsync = false,
         followWindow = false;
};

int runView(const RenderOptions& ro, const ViewOptions& vo, CLI::App& app) {
#ifdef LUCERNA_HAVE_VIEWER
    viewer::ViewerOptions o;
    try {
        if (!vo.window.empty()) std::tie(o.windowWidth, o.windowHeight) = parseSize(vo.window);
        if (!vo.stats.empty() && vo.stats != "json")
            throw CLI::ValidationError("--stats", "expected json, got '" + vo.stats + "'");
        if (vo.frames < 0) throw CLI::ValidationError("--frames", "must be >= 0 (0: interactive)");
        if (vo.lights < 0 || vo.lights > 1000000)
            throw CLI::ValidationError("--lights", "must be in 0..1000000");
        if (!(vo.scale >= 0.05f && vo.scale <= 1.0f))
            throw CLI::ValidationError("--scale", "must be in 0.05..1");
        float lo = 1, hi = 2;
        char comma = 0, extra = 0;
        if (vo.lightRange == "large") lo = 35, hi = 40;
        else if (vo.lightRange != "small" &&
                 (std::sscanf(vo.lightRange.c_str(), "%f%c%f%c", &lo, &comma, &hi, &extra) != 3 ||
                  comma != ',' || !(lo > 0) || !(hi >= lo) || !std::isfinite(hi)))
            throw CLI::ValidationError("--light-range", "expected small (1-2), large (35-40) or "
                                                        "MIN,MAX with 0 < MIN <= MAX, got '" +
                                                            vo.lightRange + "'");
        o.generated.rangeMin = lo, o.generated.rangeMax = hi;
    } catch (const CLI::Error& e) {
        app.exit(e);
        return kUsageError;
    }
    RenderSettings settings;
    LoadedScene loaded;
    if (int code = settingsFromOptions(ro, app, "view", settings, loaded, o.source)) return code;
    o.scene = std::move(loaded);
    o.settings = settings;
    o.generated.enabled = vo.lights > 0;
    o.generated.count = vo.lights > 0 ? vo.lights : o.generated.count;
    o.generated.seed = vo.lightSeed;
    o.generated.intensity = vo.lightIntensity;
    o.generated.replaceSceneLights = !vo.keepSceneLights;
    o.animation.enabled = vo.animate;
    o.animation.speed = vo.animateSpeed;
    o.followWindow = vo.followWindow;
    o.renderScale = vo.scale;
    o.orbit = !vo.fly;
    o.panels = vo.panels == "all" ? viewer::UiState::Panels::All
               : vo.panels == "stats" ? viewer::UiState::Panels::Stats
                                      : viewer::UiState::Panels::None;
    o.vsync = vo.vsync;
    o.frames = vo.frames;
    o.screenshot = vo.screenshot;
    o.screenshotDir = vo.screenshotDir;
    o.statsJson = vo.stats == "json";
    return viewer::runViewer(std::move(o));
#else
    (void)ro, (void)vo, (void)app;
    fmt::print(stderr, "lucerna view: this build has no viewer (it needs SDL2 and Dear ImGui: "
                       "apt-get install libsdl2-dev libimgui-dev, then configure again)\n");
    return kRuntimeError;
#endif
}

int runInfo() {
    fmt::print("lucerna {}\n", LUCERNA_VERSION);
    fmt::print("simd: {} ({} lanes per kernel, {} native float lanes)\n", simd::targetName(),
               simd::kLanes, simd::nativeLanes());
    fmt::print("threads: {} hardware\n", ThreadPool::hardwareThreads());
    return 0;
}

// The options render and view share: what the frame looks like.
void addRenderOptions(CLI::App* cmd, RenderOptions& ro) {
    cmd->add_option("--size", ro.size, "WIDTHxHEIGHT (default 1280x720 or the scene's)");
    cmd->add_option("--threads", ro.threads, "worker threads (0: all)");
    cmd->add_option("--view", ro.view,
                    "shaded, depth, normal, primitive-id, overdraw, ambient, diffuse, "
                    "specular, emission, albedo, shadow-map, shadow-mask, izb-samples, "
                    "shadow-error, penumbra");
    cmd->add_option("--encoding", ro.encoding, "PNG encoding: srgb (default) or linear");
    cmd->add_option("--shading", ro.shading, "shading frequency: flat, gouraud, phong (default)");
    cmd->add_option("--specular", ro.specular, "specular model: phong or blinn (default)");
    cmd->add_option("--tonemap", ro.toneMap, "tone curve: clamp (default), reinhard, aces");
    cmd->add_option("--pipeline", ro.pipeline,
                    "forward (default), deferred, forward-plus or clustered");
    cmd->add_flag("--depth-prepass", ro.depthPrepass, "forward: depth pass first, then shade the visible fragments");
    cmd->add_flag("--rasterize-twice", ro.rasterizeTwice,
                  "with a depth pre-pass (forward-plus, clustered, forward --depth-prepass): rasterize again with depth EQUAL to shade, instead of shading the fragments the pre-pass kept");
    cmd->add_flag("--front-to-back", ro.frontToBack, "forward: draw opaque objects nearest first");
    cmd->add_flag("--all-lights", ro.allLights,
                  "forward: every fragment evaluates every light (no per-object light culling)");
    cmd->add_option("--shadows", ro.shadows, "shadows: none (default), map, raytraced or izb");
    cmd->add_option("--shadow-map-size", ro.shadowMapSize,
                    "shadow map texels per side (cube maps: per face; default 2048)");
    cmd->add_option("--pcf", ro.pcf, "shadow map PCF kernel side, odd (default 1: hard)");
    cmd->add_option("--shadow-bias", ro.shadowBias,
                    "shadow map biases CONSTANT,SLOPE,NORMAL in texels (default 0.5,1,1)");
    cmd->add_flag("--no-pcss", ro.noPcss, "area lights: hard shadow maps instead of PCSS");
    cmd->add_option("--soft-shadows", ro.softShadows,
                    "area lights' shadow maps: pcss (default), multimap (one hard map per "
                    "light sample, averaged) or hard (one map from the centre)");
    cmd->add_option("--multi-map-size", ro.multiMapSize,
                    "texels per cube face of each multimap sample map (default 512)");
    cmd->add_option("--area-samples", ro.areaSamples,
                    "samples per area light, for lighting and shadow rays (0: the light's)");
    cmd->add_option("--shadow-light", ro.shadowLight,
                    "light index the shadow-map and shadow-mask views show (default: first)");
    cmd->add_option("--texture-filter", ro.textureFilter,
                    "nearest, bilinear or trilinear (default: mipmapped)");
    cmd->add_option("--exposure", ro.exposure, "exposure in EV stops (colour × 2^stops)");
    cmd->add_option("--fog-distance", ro.fogDistance,
                    "fog distance: plane (eye-plane depth) or radial; overrides the scene");
    cmd->add_option("--camera", ro.camera, "index of the scene camera to use");
    cmd->add_option("--preset", ro.preset,
                    "settings bundle applied before the other options: none, opengl "
                    "(OpenGL 2.1 fixed function: Gouraud, Blinn, linear, ...)");
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Lucerna: real-time lighting and shading, rendered in software"};
    app.set_version_flag("--version", LUCERNA_VERSION);
    app.require_subcommand(0, 1);

    RenderOptions ro;
    CLI::App* render = app.add_subcommand("render", "render a scene to an image (default: builtin:demo)");
    CLI::Option* renderScene =
        render->add_option("scene", ro.scene, "SCENE.toml, .gltf, .glb, .obj or builtin:NAME");
    render->add_option("-o,--output", ro.output, "output image (.png, .pfm, .exr)");
    addRenderOptions(render, ro);
    render->add_option("--settings", ro.settingsFile,
                       "a saved view (the JSON of a viewer screenshot): its scene, camera, "
                       "lights, fog and settings; later options override them");
    render->add_option("--stats", ro.stats, "print frame statistics to stdout: json");

    ViewOptions vo;
    CLI::App* view = app.add_subcommand("view", "an interactive window over the renderer "
                                                "(--frames N: headless run, then exit)");
    CLI::Option* viewScene =
        view->add_option("scene", ro.scene, "SCENE.toml, .gltf, .glb, .obj or builtin:NAME");
    addRenderOptions(view, ro);
    view->add_option("--settings", ro.settingsFile, "start from a saved view (a screenshot's JSON)");
    view->add_option("--window", vo.window, "window WIDTHxHEIGHT (default: the render size)");
    view->add_flag("--follow-window", vo.followWindow, "render size follows the window (x --scale)");
    view->add_option("--scale", vo.scale, "with --follow-window: render size / window size");
    view->add_option("--lights", vo.lights, "generate N point lights (0: the scene's lights)");
    view->add_option("--light-range", vo.lightRange, "generated lights' range: small (1-2), "
                                                     "large (35-40) or MIN,MAX");
    view->add_option("--light-seed", vo.lightSeed, "generated lights' seed (default 2012)");
    view->add_option("--light-intensity", vo.lightIntensity, "generated lights' intensity");
    view->add_flag("--keep-scene-lights", vo.keepSceneLights, "generated lights besides the scene's");
    view->add_flag("--animate", vo.animate, "lights orbit the scene's centre (seeded speeds)");
    view->add_option("--animate-speed", vo.animateSpeed, "fastest light's angular speed, rad/s");
    view->add_flag("--fly", vo.fly, "start in fly mode (default: orbit)");
    view->add_option("--panels", vo.panels, "what is drawn over the frame: all (controls and "
                                            "stats, default), stats or none (Tab cycles)")
        ->check(CLI::IsMember({"all", "stats", "none"}));
    view->add_flag("--vsync", vo.vsync, "wait for the display's refresh");
    view->add_option("--frames", vo.frames, "headless: run N frames (scripted camera) and exit");
    view->add_option("--screenshot", vo.screenshot,
                     "after the last frame write PATH.png (window), PATH.frame.png and PATH.json");
    view->add_option("--screenshot-dir", vo.screenshotDir, "where F12 writes lucerna-NNNN.png");
    view->add_option("--stats", vo.stats, "print the run's statistics to stdout on exit: json");

    BenchOptions bo;
    CLI::App* bench = app.add_subcommand("bench", "benchmarks: raster, pipelines, shadows");
    bench->add_option("mode", bo.mode, "raster, pipelines or shadows")->required();
    bench->add_option("--size", bo.size, "WIDTHxHEIGHT (default 1280x720)");
    bench->add_option("--threads", bo.threads, "thread counts to run, e.g. 1,2 (default: 1 and all)")
        ->delimiter(',');
    bench->add_option("--frames", bo.frames, "frames per measurement (median reported)");
    bench->add_option("--scene", bo.scenes, "scenes (default builtin:triangles-1m, builtin:atrium)")
        ->delimiter(',');
    bench->add_option("--json", bo.json, "also write the results as JSON to this file");
    bench->add_option("--lights", bo.lights, "pipelines: light counts (default 1,16,...,16384)")
        ->delimiter(',');
    bench->add_option("--ranges", bo.ranges, "pipelines: small (1-2), large (35-40) (default both)")
        ->delimiter(',');
    bench->add_option("--pipelines", bo.pipelines, "pipelines to compare (default: forward,deferred,forward-plus,clustered; also forward-all-lights)")
        ->delimiter(',');
    bench->add_option("--out", bo.out, "pipelines: write pipelines.csv/.json/.svg/.png here");
    bench->add_option("--techniques", bo.techniques, "shadows: map, raytraced, izb (default: map, raytraced)")
        ->delimiter(',');
    bench->add_option("--lights-to-test", bo.lightsToTest,
                      "shadows: how many of the scene's lights to time, one at a time (default 2)");
    bench->add_option("--budget-ms", bo.budgetMs,
                      "pipelines: stop a line after a frame slower than this (default 3000)");

    app.add_subcommand("info", "version, SIMD target and thread count");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : kUsageError;
    }
    try {
        if (app.got_subcommand("info")) return runInfo();
        if (app.got_subcommand("view")) {
            ro.sceneGiven = viewScene->count() > 0;
            return runView(ro, vo, *view);
        }
        ro.sceneGiven = renderScene->count() > 0;
        if (app.got_subcommand("bench")) {
            auto size = bo.size.empty() ? std::pair{1280, 720} : parseSize(bo.size);
            return runBench(bo, size.first, size.second);
        }
        return runRender(ro, *render);  // no subcommand: render the demo
    } catch (const CLI::Error& e) {
        fmt::print(stderr, "lucerna: {}\n", e.what());
        return kUsageError;
    } catch (const Error& e) {
        fmt::print(stderr, "lucerna: error: {}\n", e.what());
        return kRuntimeError;
    } catch (const std::exception& e) {
        fmt::print(stderr, "lucerna: error: {}\n", e.what());
        return kRuntimeError;
    }
}
