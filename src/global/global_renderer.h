// The ray-traced methods behind one door (the renderer's, src/render/renderer.cpp, for any
// RenderMethod but Raster): builds the frame's TraceScene, runs the method's tracer for the
// settings' samples per pixel and returns the mean radiance per pixel — linear, unclamped,
// before exposure and tone curve. Kept from frame to frame so that a progressive caller (the
// viewer while the camera is still, `lucerna render --progressive`) can add samples to the last
// image instead of starting over: the samples of a pixel are numbered, so n frames of k samples
// give the image of one frame of n·k. The BVH is kept from frame to frame while the geometry
// stays the same (TraceScene::geometryKey): a camera or light that moves costs no rebuild.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/frame_stats.h"
#include "core/image.h"
#include "core/parallel.h"
#include "global/accumulation.h"
#include "global/trace_scene.h"

namespace lucerna::global {

class GlobalRenderer {
public:
    GlobalRenderer();
    ~GlobalRenderer();

    // Traces `passSamples` (≤ 0: settings.trace.samples(settings.method)) samples per pixel of
    // `settings.method` and writes the mean of all the image's samples to `radiance`
    // (width × height, alpha 1). `accumulate`: the scene and the settings are those of the last
    // call — add the samples to its image (the scene is not rebuilt); otherwise start over. Stats:
    // passes "build" (BVH, vertices) and "trace", the samples per pixel so far and the rays traced
    // by kind.
    void render(const Scene& scene, const RenderSettings& settings, const Camera& camera,
                const std::vector<shading::MipTexture>& textures, const ThreadPool& pool,
                bool accumulate, int passSamples, Image& radiance, FrameStats& stats);

    // Memory held: the BVH and the accumulation buffer.
    size_t memoryBytes() const;

private:
    std::unique_ptr<TraceScene> scene_;
    uint64_t geometryKey_ = 0;  // of scene_'s BVH, kept while the geometry stays the same
    Accumulation accumulation_;
    RenderSettings settings_;  // of the image in accumulation_
};

}  // namespace lucerna::global
