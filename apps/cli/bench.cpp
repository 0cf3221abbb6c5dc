// `lucerna bench raster`: throughput of the whole geometry + raster path (vertex transform,
// clip, setup, binning, tile rasterization with depth test and write) on built-in scenes, as
// the median over repeated frames, for each thread count.
#include "bench.h"
#include "timed_frames.h"

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/parallel.h"
#include "core/statistics.h"
#include "io/image_io.h"
#include "io/scene_loader.h"
#include "io/settings_json.h"
#include "io/stats_json.h"
#include "option_checks.h"
#include "progress.h"
#include "render/frame_warnings.h"
#include "render/renderer.h"
#include "scene/settings_schema.h"

using namespace lucerna;

namespace {

int benchRaster(const BenchOptions& o, int width, int height) {
    std::vector<std::string> scenes = o.scenes;
    if (scenes.empty()) scenes = {"builtin:triangles-1m", "builtin:atrium"};
    std::vector<int> threads = o.threads;
    if (threads.empty()) {
        threads = {1};
        if (ThreadPool::hardwareThreads() > 1) threads.push_back(ThreadPool::hardwareThreads());
    }
    if (o.frames < 1) fail("--frames must be >= 1, got {}", o.frames);

    nlohmann::ordered_json results = nlohmann::ordered_json::array();
    fmt::print("{:<22} {:>7} {:>10} {:>9} {:>8} {:>8} {:>8} {:>10} {:>10}\n", "scene", "threads",
               "triangles", "frame ms", "vertex", "setup", "raster", "Mtri/s", "Mfrag/s");
    std::fflush(stdout);
    cli::Progress progress("raster", int(scenes.size() * threads.size()));
    for (const std::string& name : scenes) {
        progress.begin(fmt::format("{} (loading)", name));
        LoadedScene loaded = loadScene(name);
        RenderSettings settings;
        settings.width = width;
        settings.height = height;
        settings.view = DebugView::Depth;
        for (int t : threads) {
            progress.begin(fmt::format("{} {} threads", name, t == 0 ? "all" : std::to_string(t)));
            Renderer renderer(t);
            std::vector<double> total, vertex, setup, raster;
            FrameStats last;
            for (int f = 0; f < o.frames + 2; ++f) {
                Frame frame = renderer.render(loaded.scene, settings);
                if (f < 2) continue;  // warm-up: first-touch allocation, caches
                last = frame.stats;
                double v = passMs(last, "vertex"), s = passMs(last, "geometry"),
                       r = passMs(last, "raster");
                vertex.push_back(v);
                setup.push_back(s);
                raster.push_back(r);
                total.push_back(v + s + r);
            }
            double ms = median(total);
            double mtri = double(last.trianglesIn) / (ms * 1e3);
            double mfrag = double(last.fragments) / (ms * 1e3);
            progress.clear();
            fmt::print(
                "{:<22} {:>7} {:>10} {:>9.2f} {:>8.2f} {:>8.2f} {:>8.2f} {:>10.1f} {:>10.1f}\n",
                name, renderer.threadCount(), last.trianglesIn, ms, median(vertex), median(setup),
                median(raster), mtri, mfrag);
            nlohmann::ordered_json j;
            j["scene"] = name;
            j["threads"] = renderer.threadCount();
            j["width"] = width;
            j["height"] = height;
            j["frames"] = o.frames;
            j["triangles_in"] = last.trianglesIn;
            j["triangles_rasterized"] = last.trianglesRasterized;
            j["fragments"] = last.fragments;
            j["median_ms"] = ms;
            j["vertex_ms"] = median(vertex);
            j["setup_ms"] = median(setup);
            j["raster_ms"] = median(raster);
            j["triangles_per_second"] = mtri * 1e6;
            j["fragments_per_second"] = mfrag * 1e6;
            results.push_back(j);
            // The results so far, after each one: an interrupted run keeps them.
            if (!o.json.empty()) writeFileAtomic(o.json, results.dump(2) + "\n");
            progress.done();
        }
    }
    return 0;
}

}  // namespace

int benchFrame(const BenchOptions& o, const Scene& scene, const RenderSettings& settings,
               const std::string& source) {
    Renderer renderer(settings.threads);
    cli::Progress progress("frame", o.frames + 1);
    progress.begin(source + " (first frame: warm-up)");
    const TimedFrames timed = timeFrames(renderer, scene, settings, o.frames,
                                         std::numeric_limits<double>::infinity(), [&] {
                                             if (progress.doneCount() == 0) progress.begin(source);
                                             progress.done();
                                         });
    progress.finish();
    const std::vector<double>& frames = timed.frameMs;
    const PassTimes& passes = timed.passes;
    const FrameStats& last = timed.last;
    const double ms = median(frames);
    for (const std::string& w : frameWarnings(last)) fmt::print(stderr, "warning: {}\n", w);
    fmt::print("{} {}x{}, {} threads, {} frames: median {:.2f} ms (min {:.2f}, max {:.2f})\n",
               source, settings.width, settings.height, renderer.threadCount(), o.frames, ms,
               percentile(frames, 0), percentile(frames, 100));
    for (const auto& [name, samples] : passes.samples)
        fmt::print("  {:<16} {:>9.2f} ms\n", name, median(samples));
    if (!o.json.empty()) {
        nlohmann::ordered_json j;
        j["scene"] = source;
        j["settings"] = nlohmann::ordered_json::parse(settingsToJson(settings));
        j["threads"] = renderer.threadCount();
        j["frames"] = o.frames;
        j["median_ms"] = ms;
        j["min_ms"] = percentile(frames, 0);
        j["max_ms"] = percentile(frames, 100);
        j["passes_median_ms"] = medianPassesJson(passes);
        j["triangles_in"] = last.trianglesIn;
        j["fragments"] = last.fragments;
        writeFileAtomic(o.json, j.dump(2) + "\n");
    }
    return 0;
}

std::pair<int, int> checkBenchOptions(const BenchOptions& o, const std::string& mode) {
    auto invalid = [](const char* flag, const std::string& message) {
        throw CLI::ValidationError(flag, message);
    };
    const std::pair<int, int> size =
        o.sizeGiven ? cli::parseSize(o.size, "--size") : std::pair{1280, 720};
    if (o.frames < 1 || o.frames > 1000000)
        invalid("--frames", fmt::format("expected an integer in [1, 1000000], got '{}'", o.frames));
    const RenderSettings defaults;
    double maxThreads = 0;
    visitSettings(defaults, [&](const SettingSpec& spec, const auto&) {
        if (std::string_view(spec.key) == "threads") maxThreads = spec.range.hi;
    });
    for (int t : o.threads)
        if (t < 0 || t > maxThreads)
            invalid("--threads", fmt::format("expected an integer in [0, {}] (0: all hardware "
                                             "threads), got '{}'",
                                             maxThreads, t));
    if (mode == "pipelines") {
        for (int n : o.lights)
            if (n < 1 || n > 1000000)
                invalid("--lights", fmt::format("expected counts in [1, 1000000], got '{}'", n));
        for (const std::string& r : o.ranges)
            if (r != "small" && r != "large")
                invalid("--ranges", fmt::format("unknown range '{}', expected small or large", r));
        for (const std::string& p : o.pipelines)
            if (p != "forward-all-lights") {
                try {
                    (void)parseEnum<PipelineKind>(p);
                } catch (const Error& e) {
                    invalid("--pipelines", std::string(e.what()) + " or forward-all-lights");
                }
            }
        if (!(o.budgetMs > 0) || !std::isfinite(o.budgetMs))
            invalid(
                "--budget-ms",
                fmt::format("expected a finite number of milliseconds > 0, got '{}'", o.budgetMs));
        if (o.outGiven) cli::checkOutputDirectory(o.out, "--out", true);
    }
    if (mode == "shadows") {
        for (const std::string& t : o.techniques) {
            ShadowTechnique technique{};
            try {
                technique = parseEnum<ShadowTechnique>(t);
            } catch (const Error& e) {
                invalid("--techniques", e.what());
            }
            if (technique == ShadowTechnique::None)
                invalid("--techniques", "'none' has nothing to time; expected a technique");
        }
        if (o.lightsToTest < 1 || o.lightsToTest > 1024)
            invalid("--lights-to-test",
                    fmt::format("expected an integer in [1, 1024], got '{}'", o.lightsToTest));
    }
    if (o.jsonGiven) cli::checkFileOutput(o.json, "--json");
    return size;
}

int runBench(const BenchOptions& o, int width, int height) {
    if (o.mode == "raster") return benchRaster(o, width, height);
    if (o.mode == "pipelines") return benchPipelines(o, width, height);
    if (o.mode == "shadows") return benchShadows(o, width, height);
    fail("unknown bench mode '{}', expected: raster, pipelines or shadows", o.mode);
}
