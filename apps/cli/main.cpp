// The `lucerna` command line (conventions of pbrt and Mitsuba): render, view, bench, info, export.
// Exit codes: 0 success, 1 runtime error (bad scene file, failed write), 2 usage error.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <array>
#include <atomic>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <tuple>

#include "bench.h"
#include "build_info.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/timer.h"
#include "io/image_io.h"
#include "io/scene_loader.h"
#include "io/settings_json.h"
#include "io/stats_json.h"
#include "option_checks.h"
#include "render/frame_warnings.h"
#include "render/renderer.h"
#include "scene_commands.h"
#include "settings_options.h"
#include "shading/tonemap.h"
#include "simd/simd.h"
#ifdef LUCERNA_HAVE_VIEWER
#include "viewer.h"
#endif

using namespace lucerna;

namespace {

constexpr int kUsageError = 2;
constexpr int kRuntimeError = 1;

// `render --stats json`: the scene, every setting, then the frame's statistics.
nlohmann::ordered_json statsJson(const FrameStats& s, const RenderSettings& settings,
                                 const std::string& scene) {
    nlohmann::ordered_json j;
    j["scene"] = scene;
    j["settings"] = nlohmann::ordered_json::parse(settingsToJson(settings));
    j.update(frameStatsJson(s));
    return j;
}

struct RenderOptions {
    std::string scene = "builtin:demo";
    std::string output = "render.png";
    std::string stats, preset;
    cli::SettingsOptions settings;  // every render setting, from the schema
    cli::LightOptions lights;
    std::string settingsFile;  // render: a viewer screenshot's JSON (--settings)
    bool sceneGiven = false;   // the positional SCENE was on the command line
    // render, ray-traced methods: keep adding passes of --spp samples for this many seconds
    // (< 0: not progressive; 0: until interrupted), rewriting the output after each pass.
    double progressive = -1;
};

// Whether `path` is a float image (.exr, .pfm): the ray-traced methods write their radiance.
bool floatImage(const std::string& path) {
    const std::string ext = std::filesystem::path(path).extension().string();
    std::string lower;
    for (char c : ext) lower += char(std::tolower(static_cast<unsigned char>(c)));
    return lower == ".exr" || lower == ".pfm";
}

// The frame's image as written to `path`: a ray-traced method's unclamped radiance times the
// exposure into a float image; otherwise the resolved image.
void writeFrame(const std::string& path, const Frame& frame, const RenderSettings& settings) {
    if (frame.radiance.empty() || !floatImage(path)) {
        writeImage(path, frame.image, frame.encoding);
        return;
    }
    Image out = frame.radiance;
    const float scale = shading::exposureScale(settings.exposure);
    for (Vec4f& p : out.pixels()) p = {p.x * scale, p.y * scale, p.z * scale, 1.0f};
    writeImage(path, out, Encoding::Linear);
}

std::atomic<bool> gInterrupted{false};

// The indices into the scene that the options name: a camera and a light that exist. Throws
// Error naming the flag and the count. `lights`: how many the frame will have (the viewer
// generates its own after this check).
void checkSceneIndices(const RenderSettings& settings, const Scene& scene, size_t lights) {
    if (settings.camera >= 0 && size_t(settings.camera) >= scene.cameras.size())
        fail(
            "--camera: camera {} does not exist: the scene has {} camera{} (0..{}; -1: the "
            "scene's active one)",
            settings.camera, scene.cameras.size(), scene.cameras.size() == 1 ? "" : "s",
            int(scene.cameras.size()) - 1);
    const int light = settings.shadowOptions.debugLight;
    if (light >= 0 && size_t(light) >= lights)
        fail("--shadow-light: light {} does not exist: the frame has {} light{}{}", light, lights,
             lights == 1 ? "" : "s",
             lights == 0 ? "" : fmt::format(" (0..{}; -1: the first shadowed one)", lights - 1));
}

// The options of render, view and bench frame, checked, with the scene they name loaded.
// Returns the exit code of a usage error, or 0 with `settings` and `loaded` filled: the scene
// file's [render] defaults (or a saved view), then the preset, then the explicit options;
// generated lights (except for the viewer, which generates its own) replace or join the
// scene's; `source` is what the scene was loaded from (the saved view's scene unless one was
// named).
// `checkOutputs` checks the command's output paths among the usage checks: it throws
// CLI::Error for a name that cannot be right, Error for a folder that cannot be written.
int settingsFromOptions(const RenderOptions& o, CLI::App& app, const char* command,
                        bool generateLights, RenderSettings& settings, LoadedScene& loaded,
                        std::string& source, const std::function<void()>& checkOutputs) {
    // Options are checked before any work, so a usage error never loads a scene.
    Preset preset = Preset::None;
    try {
        if (!o.preset.empty()) {
            try {
                preset = parseEnum<Preset>(o.preset);
            } catch (const Error& e) {
                throw CLI::ValidationError("--preset", e.what());
            }
        }
        RenderSettings scratch;
        o.settings.applyTo(scratch);
        o.lights.check();
        if (!o.stats.empty() && o.stats != "json")
            throw CLI::ValidationError("--stats", "expected json, got '" + o.stats + "'");
        if (checkOutputs) checkOutputs();
    } catch (const CLI::Error& e) {
        app.exit(e);  // prints the message in CLI11's format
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
        settings = loaded.settings;
    }
    for (const std::string& w : loaded.warnings) fmt::print(stderr, "warning: {}\n", w);
    applyPreset(preset, settings);  // over the scene's defaults, under the explicit options
    o.settings.applyTo(settings);
    if (generateLights) o.lights.applyTo(loaded.scene, source);
    try {
        settings.validate();  // combinations of options (a view its pipeline lacks, ...)
        const size_t sceneLights = loaded.scene.lights.size();
        const size_t generated = size_t(std::max(o.lights.count, 0));
        checkSceneIndices(settings, loaded.scene,
                          generateLights || generated == 0 ? sceneLights
                          : o.lights.keepSceneLights       ? sceneLights + generated
                                                           : generated);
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
    if (int code = settingsFromOptions(o, app, "render", true, settings, loaded, source,
                                       [&] { cli::checkImageOutput(o.output, "--output"); }))
        return code;
    Renderer renderer(settings.threads);
    Frame frame = renderer.render(loaded.scene, settings);
    for (const std::string& w : frameWarnings(frame.stats)) fmt::print(stderr, "warning: {}\n", w);
    writeFrame(o.output, frame, settings);
    if (o.progressive >= 0 && settings.method != RenderMethod::Raster) {
        // Passes of --spp samples added to the image, each written out (atomically), until the
        // time is up or SIGINT/SIGTERM; the file always holds the last finished pass.
        std::signal(SIGINT, [](int) { gInterrupted = true; });
        std::signal(SIGTERM, [](int) { gInterrupted = true; });
        Timer timer;
        frame.accumulate = true;
        while (!gInterrupted && (o.progressive == 0 || timer.elapsedMs() < o.progressive * 1e3)) {
            renderer.render(loaded.scene, settings, frame);
            writeFrame(o.output, frame, settings);
            fmt::print(stderr, "{} samples per pixel ({:.1f} s)\n", frame.stats.samplesPerPixel,
                       timer.elapsedMs() / 1e3);
        }
    }
    if (o.stats == "json")
        fmt::print("{}\n", statsJson(frame.stats, settings, loaded.scene.name).dump());
    else
        fmt::print(stderr, "wrote {} ({}x{}, {:.2f} ms)\n", o.output, settings.width,
                   settings.height, frame.stats.frameMs);
    return 0;
}

// `lucerna view`'s own options (the frame's are RenderOptions).
// `lucerna view`'s own options (the frame's are RenderOptions).
struct ViewOptions {
    std::string window, stats, screenshot, screenshotDir = ".";
    int frames = 0;
    float scale = 1.0f, animateSpeed = 0.5f;
    std::string panels = "all";
    bool animate = false, fly = false, vsync = false, followWindow = false, anyDisplay = false;
    // --screenshot, --window were on the command line (even if empty)
    bool screenshotGiven = false, windowGiven = false;
};

int runView(const RenderOptions& ro, const ViewOptions& vo, CLI::App& app) {
#ifdef LUCERNA_HAVE_VIEWER
    viewer::ViewerOptions o;
    try {
        if (vo.windowGiven)
            std::tie(o.windowWidth, o.windowHeight) = cli::parseSize(vo.window, "--window");
        if (!vo.stats.empty() && vo.stats != "json")
            throw CLI::ValidationError("--stats", "expected json, got '" + vo.stats + "'");
        if (vo.frames < 0 || vo.frames > 1000000)
            throw CLI::ValidationError("--frames", "must be in 0..1000000 (0: interactive)");
        if (!(vo.scale >= 0.05f && vo.scale <= 1.0f))
            throw CLI::ValidationError("--scale", "must be in 0.05..1");
        if (!(vo.animateSpeed >= 0 && vo.animateSpeed <= 1000))
            throw CLI::ValidationError("--animate-speed", "must be a number in 0..1000 rad/s");
        ro.lights.check();
        std::tie(o.generated.rangeMin, o.generated.rangeMax) = ro.lights.rangeInterval();
    } catch (const CLI::Error& e) {
        app.exit(e);
        return kUsageError;
    }
    RenderSettings settings;
    LoadedScene loaded;
    auto checkOutputs = [&] {
        if (vo.screenshotGiven) cli::checkPngOutput(vo.screenshot, "--screenshot");
        cli::checkOutputDirectory(vo.screenshotDir, "--screenshot-dir", false);
    };
    if (int code =
            settingsFromOptions(ro, app, "view", false, settings, loaded, o.source, checkOutputs))
        return code;
    o.scene = std::move(loaded);
    o.settings = settings;
    const cli::LightOptions& lights = ro.lights;
    o.generated.enabled = lights.count > 0;
    o.generated.count = lights.count > 0 ? lights.count : o.generated.count;
    o.generated.seed = lights.seed;
    o.generated.intensity = lights.intensity;
    o.generated.replaceSceneLights = !lights.keepSceneLights;
    o.animation.enabled = vo.animate;
    o.animation.speed = vo.animateSpeed;
    o.followWindow = vo.followWindow;
    o.renderScale = vo.scale;
    o.orbit = !vo.fly;
    o.panels = vo.panels == "all"     ? viewer::UiState::Panels::All
               : vo.panels == "stats" ? viewer::UiState::Panels::Stats
                                      : viewer::UiState::Panels::None;
    o.vsync = vo.vsync;
    o.anyDisplay = vo.anyDisplay;
    o.frames = vo.frames;
    o.screenshot = vo.screenshot;
    o.screenshotDir = vo.screenshotDir;
    o.statsJson = vo.stats == "json";
    return viewer::runViewer(std::move(o));
#else
    (void)ro, (void)vo, (void)app;
    fmt::print(stderr,
               "lucerna view: this build has no viewer (it needs SDL2 and Dear ImGui: "
               "apt-get install libsdl2-dev libimgui-dev, then configure again)\n");
    return kRuntimeError;
#endif
}

// `lucerna bench frame SCENE [render options] --frames N [--json F]`: the median frame and
// passes of one scene file with its own lights and settings (after one warm-up frame).
int runBenchFrame(const RenderOptions& ro, const BenchOptions& bo, CLI::App& app) {
    RenderSettings settings;
    LoadedScene loaded;
    std::string source;
    auto checkOutputs = [&] {
        if (bo.jsonGiven) cli::checkFileOutput(bo.json, "--json");
    };
    if (int code = settingsFromOptions(ro, app, "bench frame", true, settings, loaded, source,
                                       checkOutputs))
        return code;
    return benchFrame(bo, loaded.scene, settings, source);
}

// "0.1.0 (git 1a2b3c4d5e6f, Release, GCC 12.2.0, AVX-512)": what built this binary, for
// --version and info (bug reports, benchmark records).
std::string versionText() {
#if defined(__clang__)
    const std::string compiler = "clang " __clang_version__;
#else
    const std::string compiler = "GCC " __VERSION__;
#endif
    const std::string type = LUCERNA_BUILD_TYPE;
    return fmt::format("{} (git {}, {}, {}, {})", LUCERNA_VERSION, LUCERNA_GIT_COMMIT,
                       type.empty() ? "no build type" : type, compiler, simd::targetName());
}

int runInfo(bool settings) {
    if (settings) {
        fmt::print("{}", cli::settingsMarkdown());
        return 0;
    }
    fmt::print("lucerna {}\n", versionText());
    fmt::print("simd: {} ({} lanes per kernel, {} native float lanes)\n", simd::targetName(),
               simd::kLanes, simd::nativeLanes());
    fmt::print("threads: {} hardware\n", ThreadPool::hardwareThreads());
    return 0;
}

// The options every command that renders a scene shares: the settings (from the schema), the
// preset, a saved view, the generated lights.
void addRenderOptions(CLI::App* cmd, RenderOptions& ro) {
    ro.settings.add(cmd);
    ro.lights.add(cmd);
    cmd->add_option("--preset", ro.preset,
                    "settings bundle applied before the other options: " + enumList<Preset>() +
                        " (opengl: OpenGL 2.1 fixed function: Gouraud, Blinn, linear, ...)");
    cmd->add_option("--settings", ro.settingsFile,
                    "start from a saved view (the JSON of a viewer screenshot): its scene, "
                    "camera, lights, fog and settings; the other options override them");
}

// The options of the bench modes that time built-in scenes.
void addBenchSceneOptions(CLI::App* cmd, BenchOptions& bo, const char* scenes) {
    cmd->add_option("--size", bo.size, "WIDTHxHEIGHT (default 1280x720)");
    cmd->add_option("--threads", bo.threads, "thread counts to run, e.g. 1,2 (default: 1 and all)")
        ->delimiter(',');
    cmd->add_option("--frames", bo.frames,
                    "frames per measurement, the median reported (default 15)");
    cmd->add_option("--scene", bo.scenes, scenes)->delimiter(',');
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Lucerna: real-time lighting and shading, rendered in software"};
    app.set_version_flag("--version", "lucerna " + versionText());
    app.require_subcommand(0, 1);

    RenderOptions ro;
    CLI::App* render =
        app.add_subcommand("render", "render a scene to an image (default: builtin:demo)");
    CLI::Option* renderScene =
        render->add_option("scene", ro.scene, "SCENE.toml, .gltf, .glb, .obj or builtin:NAME");
    render->add_option("-o,--output", ro.output,
                       "output image (.png, .pfm, .exr; the ray-traced methods write their "
                       "unclamped radiance, times the exposure, to .pfm and .exr)");
    render
        ->add_option("--progressive", ro.progressive,
                     "ray-traced methods: keep adding passes of --spp samples for SECONDS (0: "
                     "until interrupted), rewriting the output after each")
        ->check(CLI::NonNegativeNumber);
    addRenderOptions(render, ro);
    render->add_option("--stats", ro.stats, "print frame statistics to stdout: json");

    ViewOptions vo;
    CLI::App* view = app.add_subcommand("view",
                                        "an interactive window over the renderer "
                                        "(--frames N: headless run, then exit)");
    CLI::Option* viewScene =
        view->add_option("scene", ro.scene, "SCENE.toml, .gltf, .glb, .obj or builtin:NAME");
    addRenderOptions(view, ro);
    view->add_option("--window", vo.window, "window WIDTHxHEIGHT (default: the render size)");
    view->add_flag("--follow-window", vo.followWindow,
                   "render size follows the window (x --scale)");
    view->add_option("--scale", vo.scale, "with --follow-window: render size / window size");
    view->add_flag("--animate", vo.animate, "lights orbit the scene's centre (seeded speeds)");
    view->add_option("--animate-speed", vo.animateSpeed, "fastest light's angular speed, rad/s");
    view->add_flag("--fly", vo.fly, "start in fly mode (default: orbit)");
    view->add_option("--panels", vo.panels,
                     "what is drawn over the frame: all (controls and "
                     "stats, default), stats or none (Tab cycles)")
        ->check(CLI::IsMember({"all", "stats", "none"}));
    view->add_flag("--vsync", vo.vsync, "wait for the display's refresh");
    view->add_flag("--any-display", vo.anyDisplay,
                   "run the interactive viewer even where no one can see its window (SDL's dummy "
                   "or offscreen driver, xvfb-run): for tests and remote frame buffers");
    view->add_option("--frames", vo.frames, "headless: run N frames (scripted camera) and exit");
    view->add_option("--screenshot", vo.screenshot,
                     "after the last frame write PATH.png (window), PATH.frame.png and PATH.json");
    view->add_option("--screenshot-dir", vo.screenshotDir, "where F12 writes lucerna-NNNN.png");
    view->add_option("--stats", vo.stats, "print the run's statistics to stdout on exit: json");

    // bench: one subcommand per mode, each with only the options it honours.
    BenchOptions bo;
    CLI::App* bench =
        app.add_subcommand("bench", "benchmarks: raster, pipelines, shadows, raytrace, frame");
    bench->require_subcommand(0, 1);
    std::string unknownMode;  // a word that names no mode
    bench->add_option("mode", unknownMode, "raster, pipelines, shadows, raytrace or frame");
    CLI::App* benchRaster = bench->add_subcommand(
        "raster", "geometry + raster throughput (depth view) on built-in scenes");
    addBenchSceneOptions(benchRaster, bo, "scenes (default builtin:triangles-1m,builtin:atrium)");
    benchRaster->add_option("--json", bo.json, "also write the results as JSON to this file");

    CLI::App* benchPipelinesCmd = bench->add_subcommand(
        "pipelines", "frame time against light count for each pipeline, small and large ranges");
    addBenchSceneOptions(benchPipelinesCmd, bo, "scene (default builtin:atrium)");
    benchPipelinesCmd->add_option("--lights", bo.lights, "light counts (default 1,16,...,16384)")
        ->delimiter(',');
    benchPipelinesCmd
        ->add_option("--ranges", bo.ranges, "small (1-2), large (35-40) (default both)")
        ->delimiter(',');
    benchPipelinesCmd
        ->add_option("--pipelines", bo.pipelines,
                     "pipelines to compare (default: " + enumList<PipelineKind>() +
                         "; also forward-all-lights)")
        ->delimiter(',');
    benchPipelinesCmd->add_option("--out", bo.out, "write pipelines.csv/.json/.svg/.png here");
    benchPipelinesCmd->add_option("--budget-ms", bo.budgetMs,
                                  "stop a line after a frame slower than this (default 3000)");
    benchPipelinesCmd->add_option(
        "--chart-from", bo.chartFrom,
        "measure nothing: draw the chart of this pipelines.csv into --out");

    CLI::App* benchShadowsCmd = bench->add_subcommand(
        "shadows", "each shadow technique's time and error against ray-traced shadows");
    addBenchSceneOptions(benchShadowsCmd, bo, "scene (default builtin:demo)");
    benchShadowsCmd->add_option("--json", bo.json, "also write the results as JSON to this file");
    benchShadowsCmd
        ->add_option("--techniques", bo.techniques,
                     "shadow techniques: " + enumList<ShadowTechnique>() +
                         " but none (default: map,raytraced)")
        ->delimiter(',');
    benchShadowsCmd->add_option(
        "--lights-to-test", bo.lightsToTest,
        "how many of the scene's lights to time, one at a time (default 2)");

    CLI::App* benchRaytraceCmd = bench->add_subcommand(
        "raytrace",
        "ray-traced methods: time per frame, rays per second by kind, and raw Embree on the "
        "same primary and shadow rays");
    benchRaytraceCmd->add_option("--size", bo.size, "WIDTHxHEIGHT (default 1280x720)");
    benchRaytraceCmd->add_option("--threads", bo.threads, "thread count (default 2; 0: all)");
    benchRaytraceCmd->add_option("--frames", bo.frames,
                                 "frames per measurement, the median reported (default 5)");
    benchRaytraceCmd
        ->add_option("--scenes,--scene", bo.scenes,
                     "scenes (default builtin:cornell,builtin:glass,builtin:atrium; one this "
                     "build lacks is skipped)")
        ->delimiter(',');
    benchRaytraceCmd
        ->add_option("--methods", bo.methods, "whitted, distributed, path (default all three)")
        ->delimiter(',');
    benchRaytraceCmd->add_option(
        "--spp", bo.spp, "samples per pixel for every method (default whitted 1, others 16)");
    benchRaytraceCmd->add_option("--max-depth", bo.maxDepth,
                                 "reflected/refracted generations, path bounces (default 6)");
    benchRaytraceCmd->add_option("--out", bo.out, "write raytrace.csv and raytrace.json here");
    benchRaytraceCmd->add_option("--json", bo.json, "also write the results as JSON to this file");

    RenderOptions fo;
    CLI::App* benchFrameCmd = bench->add_subcommand(
        "frame", "the median frame and passes of any scene with any render options");
    CLI::Option* frameScene = benchFrameCmd->add_option(
        "scene", fo.scene, "SCENE.toml, .gltf, .glb, .obj or builtin:NAME (default builtin:demo)");
    addRenderOptions(benchFrameCmd, fo);
    benchFrameCmd->add_option("--frames", bo.frames,
                              "frames timed, the median reported (default 15)");
    benchFrameCmd->add_option("--json", bo.json, "also write the results as JSON to this file");

    bool infoSettings = false, infoJson = false;
    std::string infoScene;
    CLI::App* info = app.add_subcommand(
        "info", "version, SIMD target and thread count; with SCENE: what the scene holds");
    info->add_option("scene", infoScene,
                     "SCENE.toml, .gltf, .glb, .obj or builtin:NAME: its bounds, counts, "
                     "materials, textures, lights, cameras, fog and [render] defaults");
    info->add_flag("--json", infoJson, "with SCENE: the same as one JSON object");
    info->add_flag("--settings", infoSettings,
                   "instead: every render setting as a Markdown table (docs/settings.md)");

    std::string exportScene, exportOutput;
    CLI::App* exportCmd = app.add_subcommand(
        "export", "write a scene as a TOML scene file, its meshes (OBJ) and textures beside it");
    exportCmd->add_option("scene", exportScene, "SCENE.toml, .gltf, .glb, .obj or builtin:NAME")
        ->required();
    exportCmd->add_option("-o,--output", exportOutput, "the scene file to write: FILE.toml")
        ->required();

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : kUsageError;
    }
    try {
        if (app.got_subcommand("info")) {
            try {
                if (infoSettings && (!infoScene.empty() || infoJson))
                    throw CLI::ValidationError("--settings", "takes no SCENE and no --json");
                if (infoJson && infoScene.empty())
                    throw CLI::ValidationError("--json", "needs a SCENE");
            } catch (const CLI::Error& e) {
                info->exit(e);
                return kUsageError;
            }
            if (!infoScene.empty()) return cli::runSceneInfo(infoScene, infoJson);
            return runInfo(infoSettings);
        }
        if (app.got_subcommand("export")) {
            try {
                if (exportOutput.size() < 6 ||
                    exportOutput.compare(exportOutput.size() - 5, 5, ".toml") != 0)
                    throw CLI::ValidationError(
                        "--output",
                        "expected a scene file name ending in .toml, got '" + exportOutput + "'");
                cli::checkFileOutput(exportOutput, "--output");
            } catch (const CLI::Error& e) {
                exportCmd->exit(e);
                return kUsageError;
            }
            return cli::runExport(exportScene, exportOutput);
        }
        if (app.got_subcommand("view")) {
            ro.sceneGiven = viewScene->count() > 0;
            vo.screenshotGiven = view->count("--screenshot") > 0;
            vo.windowGiven = view->count("--window") > 0;
            return runView(ro, vo, *view);
        }
        ro.sceneGiven = renderScene->count() > 0;
        if (app.got_subcommand("bench")) {
            if (bench->get_subcommands().empty())
                throw CLI::ValidationError(
                    "bench", unknownMode.empty()
                                 ? "expected a mode: raster, pipelines, shadows, raytrace or frame"
                                 : "unknown mode '" + unknownMode +
                                       "', expected one of: raster, pipelines, shadows, "
                                       "raytrace, frame");
            CLI::App* mode = bench->get_subcommands().front();
            auto given = [&](const char* name) {
                const CLI::Option* option = mode->get_option_no_throw(name);
                return option && option->count() > 0;
            };
            bo.sizeGiven = given("--size");
            bo.jsonGiven = given("--json");
            bo.outGiven = given("--out");
            if (benchFrameCmd->parsed()) {
                fo.sceneGiven = frameScene->count() > 0;
                try {
                    if (bo.frames < 1 || bo.frames > 1000000)
                        throw CLI::ValidationError(
                            "--frames", fmt::format("expected an integer in [1, 1000000], got '{}'",
                                                    bo.frames));
                } catch (const CLI::Error& e) {
                    benchFrameCmd->exit(e);
                    return kUsageError;
                }
                return runBenchFrame(fo, bo, *benchFrameCmd);
            }
            bo.mode = mode->get_name();
            const bool raytrace = benchRaytraceCmd->parsed();
            if (raytrace) {
                bo.sppGiven = given("--spp");
                if (!given("--frames")) bo.frames = 5;
            }
            std::pair<int, int> size;
            try {
                size = checkBenchOptions(bo, bo.mode);
                if (raytrace) checkRaytraceOptions(bo);
            } catch (const CLI::Error& e) {
                mode->exit(e);
                return kUsageError;
            }
            if (raytrace) return benchRaytrace(bo, size.first, size.second);
            return runBench(bo, size.first, size.second);
        }
        return runRender(ro, *render);  // no subcommand: render the demo
    } catch (const CLI::Error& e) {
        fmt::print(stderr, "lucerna: {}\n", e.what());
        return kUsageError;
    } catch (const Error& e) {
        for (const std::string& w : e.warnings) fmt::print(stderr, "warning: {}\n", w);
        fmt::print(stderr, "lucerna: error: {}\n", e.what());
        return kRuntimeError;
    } catch (const std::exception& e) {
        fmt::print(stderr, "lucerna: error: {}\n", e.what());
        return kRuntimeError;
    }
}
