// `lucerna bench pipelines`: the lecture's method comparison (DESIGN §7). The
// atrium at 1280×720, Phong shading, with N point lights at seeded random positions inside
// atriumLightBounds(), N ∈ {1, 16, 64, 256, 1024, 4096, 16384}, ranges small (uniform 1–2) or
// large (uniform 35–40), for every pipeline: the median frame time over repeated frames and the
// median time of each pass. Writes a table to stdout and, with --out DIR, DIR/pipelines.csv,
// DIR/pipelines.json, and the chart DIR/pipelines.svg and DIR/pipelines.png (frame time
// against light count, one line per pipeline, one panel per range).
//
// A configuration whose median exceeds --budget-ms (default 3000) ends that pipeline's line for
// that range: larger N would only be slower, and minutes per frame would measure nothing new.
// The lights replace the atrium's own eight; their intensity falls as 1/N for the large range
// so that the image stays in range (the cost does not depend on it).
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "bench.h"
#include "chart.h"
#include "core/error.h"
#include "core/statistics.h"
#include "io/image_io.h"
#include "io/scene_loader.h"
#include "io/stats_json.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "scene/light_generator.h"
#include "timed_frames.h"

using namespace lucerna;

namespace {

struct RangeSpec {
    std::string name;
    float lo, hi;
};

struct Result {
    std::string pipeline, range;
    int lights = 0, threads = 0, frames = 0;
    double medianMs = 0;
    std::vector<std::pair<std::string, double>> passes;  // medians
    std::vector<std::pair<std::string, size_t>> memory;
    size_t fragments = 0;
};

// A pipeline as the sweep runs it: its name in --pipelines and the output, and its settings.
// "forward-all-lights" is forward with --all-lights (every light for every fragment).
struct Variant {
    std::string name;
    PipelineKind kind;
    bool allLights = false;
};

Variant parseVariant(const std::string& name) {
    if (name == "forward-all-lights") return {name, PipelineKind::Forward, true};
    try {
        return {name, parseEnum<PipelineKind>(name)};
    } catch (const Error&) {
        fail(
            "--pipelines: unknown pipeline '{}', expected forward, deferred, forward-plus, "
            "clustered or forward-all-lights",
            name);
    }
}

Color3f pipelineColor(const Variant& v) {
    if (v.allLights) return {0.55f, 0.55f, 0.55f};
    switch (v.kind) {
        case PipelineKind::Forward:
            return {0.85f, 0.2f, 0.15f};
        case PipelineKind::Deferred:
            return {0.15f, 0.4f, 0.85f};
        case PipelineKind::ForwardPlus:
            return {0.1f, 0.65f, 0.25f};
        case PipelineKind::Clustered:
            return {0.6f, 0.25f, 0.75f};
    }
    return {0, 0, 0};
}

}  // namespace

int benchPipelines(const BenchOptions& o, int width, int height) {
    std::vector<int> counts = o.lights;
    if (counts.empty()) counts = {1, 16, 64, 256, 1024, 4096, 16384};
    for (int n : counts)
        if (n < 1 || n > 1000000) fail("--lights: each count must be in 1..1000000, got {}", n);
    std::vector<RangeSpec> ranges;
    for (const std::string& r :
         o.ranges.empty() ? std::vector<std::string>{"small", "large"} : o.ranges) {
        if (r == "small")
            ranges.push_back({"small", 1.0f, 2.0f});
        else if (r == "large")
            ranges.push_back({"large", 35.0f, 40.0f});
        else
            fail("--ranges: unknown range '{}', expected small or large", r);
    }
    std::vector<Variant> variants;
    for (const std::string& p :
         o.pipelines.empty()
             ? std::vector<std::string>{"forward", "deferred", "forward-plus", "clustered"}
             : o.pipelines)
        variants.push_back(parseVariant(p));
    if (o.frames < 1) fail("--frames must be >= 1, got {}", o.frames);
    const int threads = o.threads.empty() ? 0 : o.threads.front();

    LoadedScene base = loadScene(o.scenes.empty() ? "builtin:atrium" : o.scenes.front());
    const Bounds3f lightBounds = o.scenes.empty() ? atriumLightBounds() : base.scene.bounds();
    Renderer renderer(threads);
    std::vector<Result> results;

    fmt::print("{:<18} {:>6} {:>7} {:>10}  passes (median ms)\n", "pipeline", "range", "lights",
               "frame ms");
    for (const RangeSpec& range : ranges)
        for (const Variant& variant : variants) {
            bool overBudget = false;
            for (int n : counts) {
                if (overBudget) break;
                Scene scene = base.scene;
                LightGeneratorSpec spec;
                spec.count = n;
                spec.seed = 2012;  // Olsson et al.
                spec.bounds = lightBounds;
                spec.rangeMin = range.lo;
                spec.rangeMax = range.hi;
                spec.intensity = range.name == "large" ? std::min(1.0f, 8.0f / float(n)) : 1.0f;
                scene.lights = generateLights(spec);
                RenderSettings settings;
                settings.width = width;
                settings.height = height;
                settings.pipeline = variant.kind;
                settings.forward.cullLightsPerObject = !variant.allLights;
                settings.shading = ShadingMode::Phong;

                const TimedFrames timed =
                    timeFrames(renderer, scene, settings, o.frames, o.budgetMs);
                const std::vector<double>& frameMs = timed.frameMs;
                const FrameStats& last = timed.last;
                Result r;
                r.pipeline = variant.name;
                r.range = range.name;
                r.lights = n;
                r.threads = last.threads;
                r.frames = int(frameMs.size());
                r.medianMs = median(frameMs);
                for (const auto& [name, samples] : timed.passes.samples)
                    r.passes.emplace_back(name, median(samples));
                r.memory = last.memory;
                r.fragments = last.fragments;
                std::string passText;
                for (const auto& [name, ms] : r.passes)
                    passText += fmt::format(" {} {:.2f}", name, ms);
                fmt::print("{:<18} {:>6} {:>7} {:>10.2f} {}\n", r.pipeline, r.range, n, r.medianMs,
                           passText);
                std::fflush(stdout);
                results.push_back(r);
                overBudget = r.medianMs > o.budgetMs;
            }
        }

    if (o.out.empty()) return 0;
    // CSV: one row per configuration, the passes as columns (0 where a pipeline has no such pass).
    std::vector<std::string> passNames;
    for (const Result& r : results)
        for (const auto& [name, ms] : r.passes)
            if (std::find(passNames.begin(), passNames.end(), name) == passNames.end())
                passNames.push_back(name);
    std::string csv = "pipeline,range,lights,threads,frames,median_ms";
    for (const std::string& p : passNames) csv += "," + p + "_ms";
    csv += "\n";
    nlohmann::ordered_json json = nlohmann::ordered_json::array();
    for (const Result& r : results) {
        csv += fmt::format("{},{},{},{},{},{:.3f}", r.pipeline, r.range, r.lights, r.threads,
                           r.frames, r.medianMs);
        for (const std::string& p : passNames) {
            double v = 0;
            for (const auto& [name, ms] : r.passes)
                if (name == p) v = ms;
            csv += fmt::format(",{:.3f}", v);
        }
        csv += "\n";
        nlohmann::ordered_json j;
        j["pipeline"] = r.pipeline;
        j["range"] = r.range;
        j["lights"] = r.lights;
        j["threads"] = r.threads;
        j["frames"] = r.frames;
        j["width"] = width;
        j["height"] = height;
        j["median_ms"] = r.medianMs;
        j["passes_ms"] = namedJson(r.passes);
        j["memory_bytes"] = namedJson(r.memory);
        j["fragments"] = r.fragments;
        json.push_back(j);
    }
    chart::Chart c;
    c.title = fmt::format("Many lights: atrium, {}x{}, Phong shading, {} threads", width, height,
                          results.empty() ? 0 : results.front().threads);
    c.xLabel = "lights";
    c.yLabel = "frame time (ms)";
    for (const RangeSpec& range : ranges) {
        chart::Panel panel;
        panel.title = fmt::format("range {:g}-{:g} ({})", range.lo, range.hi, range.name);
        for (const Variant& variant : variants) {
            chart::Series s;
            s.name = variant.name;
            s.color = pipelineColor(variant);
            for (const Result& r : results)
                if (r.range == range.name && r.pipeline == s.name)
                    s.points.emplace_back(double(r.lights), std::max(r.medianMs, 1e-3));
            panel.series.push_back(s);
        }
        c.panels.push_back(panel);
    }
    std::filesystem::create_directories(o.out);
    const std::string dir = o.out + "/";
    writeFileAtomic(dir + "pipelines.csv", csv);
    writeFileAtomic(dir + "pipelines.json", json.dump(2) + "\n");
    writeFileAtomic(dir + "pipelines.svg", chart::toSvg(c));
    writeImage(dir + "pipelines.png", chart::toImage(c), Encoding::Srgb);
    fmt::print("wrote {}pipelines.csv, .json, .svg, .png\n", dir);
    return 0;
}
