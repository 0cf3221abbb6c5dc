// The `lucerna` command line (conventions of pbrt and Mitsuba): render, bench, info.
// Exit codes: 0 success, 1 runtime error (bad scene file, failed write), 2 usage error.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <array>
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
    j["pixels"] = s.pixels;
    j["fragments"] = s.fragments;
    j["non_finite_values"] = s.nonFiniteValues;
    j["shadow_fallback_lanes"] = s.shadowFallbackLanes;
    nlohmann::ordered_json memory = nlohmann::ordered_json::object();
    for (const auto& [name, bytes] : s.memory) memory[name] = bytes;
    j["memory_bytes"] = memory;
    j["threads"] = s.threads;
    return j;
}

struct RenderOptions {
    std::string scene = "builtin:demo";
    std::string output = "render.png";
    std::string size, view, encoding, stats, shading, specular, toneMap, fogDistance, preset,
        textureFilter, pipeline, shadows, shadowBias, softShadows;
    bool depthPrepass = false, frontToBack = false, allLights = false, noPcss = false;
    std::optional<int> shadowMapSize, pcf, areaSamples, shadowLight, multiMapSize;
    std::optional<float> exposure;
    int threads = 0;
    int camera = -1;
};

int runRender(const RenderOptions& o, CLI::App& app) {
    RenderSettings settings;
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
        fmt::print(stderr, "lucerna render: {}\n", e.what());
        return kUsageError;
    }

    LoadedScene loaded = loadScene(o.scene);
    for (const std::string& w : loaded.warnings) fmt::print(stderr, "warning: {}\n", w);
    loaded.render.applyTo(settings);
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
    settings.threads = o.threads;
    if (o.camera >= 0) settings.camera = o.camera;
    try {
        settings.validate();  // combinations of options (a view its pipeline lacks, ...)
    } catch (const Error& e) {
        fmt::print(stderr, "lucerna render: {}\n", e.what());
        return kUsageError;
    }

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

int runInfo() {
    fmt::print("lucerna {}\n", LUCERNA_VERSION);
    fmt::print("simd: {} ({} lanes per kernel, {} native float lanes)\n", simd::targetName(),
               simd::kLanes, simd::nativeLanes());
    fmt::print("threads: {} hardware\n", ThreadPool::hardwareThreads());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Lucerna: real-time lighting and shading, rendered in software"};
    app.set_version_flag("--version", LUCERNA_VERSION);
    app.require_subcommand(0, 1);

    RenderOptions ro;
    CLI::App* render = app.add_subcommand("render", "render a scene to an image (default: builtin:demo)");
    render->add_option("scene", ro.scene, "SCENE.toml, .gltf, .glb, .obj or builtin:NAME");
    render->add_option("-o,--output", ro.output, "output image (.png, .pfm, .exr)");
    render->add_option("--size", ro.size, "WIDTHxHEIGHT (default 1280x720 or the scene's)");
    render->add_option("--threads", ro.threads, "worker threads (0: all)");
    render->add_option("--view", ro.view,
                       "shaded, depth, normal, primitive-id, overdraw, ambient, diffuse, "
                       "specular, emission, albedo, shadow-map, shadow-mask, izb-samples, "
                       "shadow-error, penumbra");
    render->add_option("--encoding", ro.encoding, "PNG encoding: srgb (default) or linear");
    render->add_option("--shading", ro.shading, "shading frequency: flat, gouraud, phong (default)");
    render->add_option("--specular", ro.specular, "specular model: phong or blinn (default)");
    render->add_option("--tonemap", ro.toneMap, "tone curve: clamp (default), reinhard, aces");
    render->add_option("--pipeline", ro.pipeline,
                       "forward (default), deferred, forward-plus or clustered");
    render->add_flag("--depth-prepass", ro.depthPrepass, "forward: depth pass first, shade with EQUAL");
    render->add_flag("--front-to-back", ro.frontToBack, "forward: draw opaque objects nearest first");
    render->add_flag("--all-lights", ro.allLights,
                     "forward: every fragment evaluates every light (no per-object light culling)");
    render->add_option("--shadows", ro.shadows, "shadows: none (default), map, raytraced or izb");
    render->add_option("--shadow-map-size", ro.shadowMapSize,
                       "shadow map texels per side (cube maps: per face; default 2048)");
    render->add_option("--pcf", ro.pcf, "shadow map PCF kernel side, odd (default 1: hard)");
    render->add_option("--shadow-bias", ro.shadowBias,
                       "shadow map biases CONSTANT,SLOPE,NORMAL in texels (default 0.5,1,1)");
    render->add_flag("--no-pcss", ro.noPcss, "area lights: hard shadow maps instead of PCSS");
    render->add_option("--soft-shadows", ro.softShadows,
                       "area lights' shadow maps: pcss (default), multimap (one hard map per "
                       "light sample, averaged) or hard (one map from the centre)");
    render->add_option("--multi-map-size", ro.multiMapSize,
                       "texels per cube face of each multimap sample map (default 512)");
    render->add_option("--area-samples", ro.areaSamples,
                       "samples per area light, for lighting and shadow rays (0: the light's)");
    render->add_option("--shadow-light", ro.shadowLight,
                       "light index the shadow-map and shadow-mask views show (default: first)");
    render->add_option("--texture-filter", ro.textureFilter,
                       "nearest, bilinear or trilinear (default: mipmapped)");
    render->add_option("--exposure", ro.exposure, "exposure in EV stops (colour × 2^stops)");
    render->add_option("--fog-distance", ro.fogDistance,
                       "fog distance: plane (eye-plane depth) or radial; overrides the scene");
    render->add_option("--camera", ro.camera, "index of the scene camera to use");
    render->add_option("--preset", ro.preset,
                       "settings bundle applied before the other options: none, opengl "
                       "(OpenGL 2.1 fixed function: Gouraud, Blinn, linear, ...)");
    render->add_option("--stats", ro.stats, "print frame statistics to stdout: json");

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
    bench->add_option("--pipelines", bo.pipelines, "pipelines to compare (default: all)")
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
