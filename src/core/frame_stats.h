// What a frame reports besides its image (DESIGN §1): time per pass, triangle and fragment
// counts, light-list statistics and the memory its buffers hold. Plain data, below every layer
// that writes it: the renderer (src/render) fills the stages it runs, a pipeline
// (src/pipelines, PassLog) its own passes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace lucerna {

struct FrameStats {
    double frameMs = 0;
    std::vector<std::pair<std::string, double>> passes;  // name → milliseconds, in order
    size_t trianglesIn = 0;                              // triangles submitted (all objects)
    size_t trianglesRasterized = 0;  // after culling, clipping and zero-coverage rejection
    // Objects wholly outside the view volume, skipped before the vertex stage, and their
    // triangles (not in trianglesIn).
    size_t objectsCulled = 0, trianglesCulled = 0;
    size_t pixels = 0;     // width × height
    size_t fragments = 0;  // fragments that passed the depth test and were shaded
    // Pixel channels that came out NaN or infinite before the resolve set them to 0: always 0
    // unless something upstream (a scene value, a bug) produced them. Tests assert it.
    size_t nonFiniteValues = 0;
    // Screen-space shadows: lanes not on their pixel's camera sample (transparent surfaces,
    // hidden fragments), answered by shadow rays instead of the mask.
    size_t shadowFallbackLanes = 0;
    // Forward+ and clustered: lights per tile (opaque lists) or per cluster, over all cells.
    std::string lightListCell;  // "tile", "cluster"; empty for the other pipelines
    size_t lightListCells = 0;
    double lightsPerCellMean = 0;
    uint32_t lightsPerCellMax = 0;
    // Memory the frame's buffers hold, by name (frame buffer, G-buffer, light lists), in bytes.
    std::vector<std::pair<std::string, size_t>> memory;
    int threads = 1;
    // Ray-traced methods (--method whitted|distributed|path): samples per pixel in the image
    // (more than this frame traced when it continued the last one), and the rays this frame
    // traced by kind; all 0 for the raster method.
    int64_t samplesPerPixel = 0;
    int64_t primaryRays = 0, secondaryRays = 0, shadowRays = 0, pathVertices = 0;
};

// The time of pass `name` in `s` (ms); 0 when the frame has no such pass.
inline double passMs(const FrameStats& s, std::string_view name) {
    for (const auto& [n, ms] : s.passes)
        if (n == name) return ms;
    return 0;
}

// Pass times over repeated frames (benchmarks, the viewer's run statistics): each pass name's
// samples, in the order the names first appeared.
struct PassTimes {
    std::vector<std::pair<std::string, std::vector<double>>> samples;

    void add(const FrameStats& s) {
        for (const auto& [name, ms] : s.passes) {
            auto it = samples.begin();
            while (it != samples.end() && it->first != name) ++it;
            if (it == samples.end()) it = samples.insert(it, {name, {}});
            it->second.push_back(ms);
        }
    }
};

}  // namespace lucerna
