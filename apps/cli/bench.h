// `lucerna bench`: benchmark modes of the CLI.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "scene/render_settings.h"
#include "scene/scene.h"

struct BenchOptions {
    std::string mode;
    std::string size;
    std::vector<int> threads;
    int frames = 15;
    std::vector<std::string> scenes;
    std::string json;
    // pipelines mode
    std::vector<int> lights;             // light counts (default 1, 16, ..., 16384)
    std::vector<std::string> ranges;     // small, large
    std::vector<std::string> pipelines;  // default: all
    std::string out;                     // directory for CSV, JSON, SVG and PNG
    double budgetMs = 3000;              // a line ends after a frame slower than this
    std::string chartFrom;               // a pipelines.csv to draw instead of measuring
    // shadows mode
    std::vector<std::string> techniques;  // default: map, raytraced
    int lightsToTest = 2;                 // the scene's first lights, one at a time
    // raytrace mode
    std::vector<std::string> methods;  // default: whitted, distributed, path
    int spp = 0;                       // with sppGiven: every method's samples per pixel
    int maxDepth = 6;
    bool sppGiven = false;
    // Which of the options above were on the command line (an empty value is then an error).
    bool sizeGiven = false, jsonGiven = false, outGiven = false;
};

// Checks the options of bench `mode` (raster, pipelines, shadows or frame) before any work and
// returns the frame size: throws CLI::ValidationError naming the option for a bad number or an
// unknown name (exit 2), lucerna::Error for an output folder that cannot be written (exit 1).
std::pair<int, int> checkBenchOptions(const BenchOptions& options, const std::string& mode);

// Returns the process exit code.
int runBench(const BenchOptions& options, int width, int height);
int benchPipelines(const BenchOptions& options, int width, int height);
int benchShadows(const BenchOptions& options, int width, int height);
// `bench raytrace` (bench_raytrace.cpp): the ray-traced methods' time per frame and rays per
// second by kind, and the renderer's primary + shadow rays against raw Embree's on the same
// rays. checkRaytraceOptions throws CLI::ValidationError naming the option (exit 2).
void checkRaytraceOptions(const BenchOptions& options);
int benchRaytrace(const BenchOptions& options, int width, int height);
// One scene as loaded, with its settings: options.frames timed frames after one warm-up; prints
// the median frame and the median of each pass, and writes them to options.json when set.
int benchFrame(const BenchOptions& options, const lucerna::Scene& scene,
               const lucerna::RenderSettings& settings, const std::string& source);
