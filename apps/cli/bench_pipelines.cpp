// `lucerna bench pipelines`: the lecture's method comparison (DESIGN §7). The
// atrium at 1280×720, Phong shading, with N point lights at seeded random positions inside
// atriumLightBounds(), N ∈ {1, 16, 64, 256, 1024, 4096, 16384}, ranges small (uniform 1–2) or
// large (uniform 35–40), for every pipeline: the median frame time over repeated frames and the
// median time of each pass. Writes a table to stdout and, with --out DIR, DIR/pipelines.csv,
// DIR/pipelines.json, and the chart DIR/pipelines.svg and DIR/pipelines.png (frame time
// against light count, one line per pipeline, one panel per range, `chart.h`). The four files
// are rewritten (atomically) after every configuration, so an interrupted sweep keeps what it
// measured. On a terminal, stderr shows a progress line (`progress.h`). --chart-from CSV draws
// the chart of a pipelines.csv written before, and measures nothing.
//
// A configuration whose median exceeds --budget-ms (default 3000) ends that pipeline's line for
// that range: larger N would only be slower, and minutes per frame would measure nothing new.
// The lights replace the atrium's own eight; their intensity falls as 1/N for the large range
// so that the image stays in range (the cost does not depend on it).
#include <fmt/format.h>
#include <pthread.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "bench.h"
#include "chart.h"
#include "core/error.h"
#include "core/statistics.h"
#include "io/image_io.h"
#include "io/scene_loader.h"
#include "io/stats_json.h"
#include "progress.h"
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
    // sRGB, the Tableau 10 palette (told apart in the common forms of colour blindness).
    if (v.allLights) return {0.50f, 0.50f, 0.50f};
    switch (v.kind) {
        case PipelineKind::Forward:
            return {0.84f, 0.15f, 0.16f};
        case PipelineKind::Deferred:
            return {0.12f, 0.47f, 0.71f};
        case PipelineKind::ForwardPlus:
            return {0.17f, 0.63f, 0.17f};
        case PipelineKind::Clustered:
            return {0.58f, 0.40f, 0.74f};
    }
    return {0, 0, 0};
}

// What the output files need besides the results.
struct Output {
    const std::vector<RangeSpec>& ranges;
    const std::vector<Variant>& variants;
    int width, height;
    double budgetMs;
};

// The chart: one panel per range, one line per pipeline.
chart::Chart chartOf(const Output& output, const std::vector<Result>& results) {
    chart::Chart c;
    c.title = fmt::format("Many lights: atrium, {}x{}, Phong shading, {} threads", output.width,
                          output.height, results.empty() ? 0 : results.front().threads);
    c.xLabel = "lights";
    c.yLabel = "frame time (ms), median";
    c.budget = output.budgetMs;
    for (const RangeSpec& range : output.ranges) {
        chart::Panel panel;
        panel.title = fmt::format("{} range: {:g}-{:g}", range.name, range.lo, range.hi);
        for (const Variant& variant : output.variants) {
            chart::Series s;
            s.name = variant.name;
            s.color = pipelineColor(variant);
            for (const Result& r : results)
                if (r.range == range.name && r.pipeline == s.name) {
                    s.points.emplace_back(double(r.lights), std::max(r.medianMs, 1e-3));
                    s.stoppedAtBudget = r.medianMs > output.budgetMs;
                }
            panel.series.push_back(s);
        }
        c.panels.push_back(panel);
    }
    return c;
}

// SIGINT, SIGTERM and SIGHUP held back while it lives: the four files are replaced together,
// so an interrupted sweep leaves them agreeing (the signal is delivered at the end of scope).
class HoldInterrupts {
public:
    HoldInterrupts() {
        sigset_t set;
        sigemptyset(&set);
        for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set, s);
        ::pthread_sigmask(SIG_BLOCK, &set, &old_);
    }
    ~HoldInterrupts() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
    HoldInterrupts(const HoldInterrupts&) = delete;
    HoldInterrupts& operator=(const HoldInterrupts&) = delete;

private:
    sigset_t old_;
};

// DIR/pipelines.csv, .json, .svg and .png for the results so far.
void writeOutputs(const std::string& out, const Output& output,
                  const std::vector<Result>& results) {
    const HoldInterrupts held;
    // CSV: one row per configuration, the passes as columns (0 where a pipeline has no such
    // pass).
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
        j["width"] = output.width;
        j["height"] = output.height;
        j["median_ms"] = r.medianMs;
        j["passes_ms"] = namedJson(r.passes);
        j["memory_bytes"] = namedJson(r.memory);
        j["fragments"] = r.fragments;
        json.push_back(j);
    }
    const chart::Chart c = chartOf(output, results);
    const std::string dir = out + "/";
    writeFileAtomic(dir + "pipelines.csv", csv);
    writeFileAtomic(dir + "pipelines.json", json.dump(2) + "\n");
    writeFileAtomic(dir + "pipelines.svg", chart::toSvg(c));
    writeFileAtomic(dir + "pipelines.png", chart::toPng(c));
}

RangeSpec rangeSpec(const std::string& name) {
    if (name == "small") return {"small", 1.0f, 2.0f};
    if (name == "large") return {"large", 35.0f, 40.0f};
    fail("--ranges: unknown range '{}', expected small or large", name);
}

std::vector<std::string> splitCsvLine(const std::string& line) {
    std::vector<std::string> fields(1);
    for (char ch : line) {
        if (ch == ',')
            fields.emplace_back();
        else if (ch != '\r')
            fields.back() += ch;
    }
    return fields;
}

// --chart-from: the chart of a pipelines.csv this command wrote, into DIR/pipelines.svg and
// .png; ranges and pipelines in the order the file has them.
int chartFromCsv(const BenchOptions& o, int width, int height) {
    if (o.out.empty()) fail("--chart-from needs --out DIR for the chart");
    std::ifstream in(o.chartFrom);
    if (!in) fail("--chart-from: cannot read {}", o.chartFrom);
    std::string line;
    std::getline(in, line);
    const std::vector<std::string> header = splitCsvLine(line);
    auto column = [&](const char* name) {
        const auto it = std::find(header.begin(), header.end(), name);
        if (it == header.end()) fail("{}: no column '{}' in the header", o.chartFrom, name);
        return size_t(it - header.begin());
    };
    const size_t pipeline = column("pipeline"), range = column("range"), lights = column("lights"),
                 threads = column("threads"), medianMs = column("median_ms");
    std::vector<Result> results;
    std::vector<RangeSpec> ranges;
    std::vector<Variant> variants;
    for (int row = 2; std::getline(in, line); ++row) {
        if (line.empty()) continue;
        const std::vector<std::string> f = splitCsvLine(line);
        if (f.size() != header.size())
            fail("{}:{}: {} fields, the header has {}", o.chartFrom, row, f.size(), header.size());
        Result r;
        r.pipeline = f[pipeline];
        r.range = f[range];
        try {
            r.lights = std::stoi(f[lights]);
            r.threads = std::stoi(f[threads]);
            r.medianMs = std::stod(f[medianMs]);
        } catch (const std::exception&) {
            fail("{}:{}: expected numbers for lights, threads and median_ms", o.chartFrom, row);
        }
        if (std::none_of(ranges.begin(), ranges.end(),
                         [&](const RangeSpec& s) { return s.name == r.range; }))
            ranges.push_back(rangeSpec(r.range));
        if (std::none_of(variants.begin(), variants.end(),
                         [&](const Variant& v) { return v.name == r.pipeline; }))
            variants.push_back(parseVariant(r.pipeline));
        results.push_back(r);
    }
    const chart::Chart c = chartOf({ranges, variants, width, height, o.budgetMs}, results);
    std::filesystem::create_directories(o.out);
    const std::string dir = o.out + "/";
    writeFileAtomic(dir + "pipelines.svg", chart::toSvg(c));
    writeFileAtomic(dir + "pipelines.png", chart::toPng(c));
    fmt::print("wrote {}pipelines.svg, .png ({} results of {})\n", dir, results.size(),
               o.chartFrom);
    return 0;
}

}  // namespace

int benchPipelines(const BenchOptions& o, int width, int height) {
    if (!o.chartFrom.empty()) return chartFromCsv(o, width, height);
    std::vector<int> counts = o.lights;
    if (counts.empty()) counts = {1, 16, 64, 256, 1024, 4096, 16384};
    for (int n : counts)
        if (n < 1 || n > 1000000) fail("--lights: each count must be in 1..1000000, got {}", n);
    std::vector<RangeSpec> ranges;
    for (const std::string& r :
         o.ranges.empty() ? std::vector<std::string>{"small", "large"} : o.ranges)
        ranges.push_back(rangeSpec(r));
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
    const Output output{ranges, variants, width, height, o.budgetMs};
    if (!o.out.empty()) std::filesystem::create_directories(o.out);

    fmt::print("{:<18} {:>6} {:>7} {:>10}  passes (median ms)\n", "pipeline", "range", "lights",
               "frame ms");
    std::fflush(stdout);
    cli::Progress progress("pipelines", int(ranges.size() * variants.size() * counts.size()));
    for (const RangeSpec& range : ranges)
        for (const Variant& variant : variants)
            for (size_t i = 0; i < counts.size(); ++i) {
                const int n = counts[i];
                progress.begin(fmt::format("{} {} lights {}", variant.name, n, range.name));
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
                progress.clear();
                fmt::print("{:<18} {:>6} {:>7} {:>10.2f} {}\n", r.pipeline, r.range, n, r.medianMs,
                           passText);
                std::fflush(stdout);
                results.push_back(r);
                // Everything measured so far is on disk after each configuration, so an
                // interrupted sweep keeps it (each file replaced atomically).
                if (!o.out.empty()) writeOutputs(o.out, output, results);
                progress.done();
                if (r.medianMs > o.budgetMs) {
                    progress.skip(int(counts.size() - i - 1));
                    break;
                }
            }
    progress.finish();
    if (!o.out.empty()) {
        if (results.empty()) writeOutputs(o.out, output, results);
        fmt::print("wrote {}/pipelines.csv, .json, .svg, .png\n", o.out);
    }
    return 0;
}
