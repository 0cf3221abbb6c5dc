#include "global/global_renderer.h"

#include "core/error.h"
#include "core/timer.h"
#include "global/path_tracer.h"
#include "global/whitted.h"

namespace lucerna::global {

GlobalRenderer::GlobalRenderer() = default;
GlobalRenderer::~GlobalRenderer() = default;

void GlobalRenderer::render(const Scene& scene, const RenderSettings& settings,
                            const Camera& camera, const std::vector<shading::MipTexture>& textures,
                            const ThreadPool& pool, bool accumulate, int passSamples,
                            Image& radiance, FrameStats& stats) {
    const bool resume = accumulate && scene_ && accumulation_.samples > 0 &&
                        accumulation_.width == settings.width &&
                        accumulation_.height == settings.height &&
                        settings_.method == settings.method;
    if (!resume) {
        const uint64_t key = TraceScene::geometryKey(scene, settings);
        std::shared_ptr<const raytrace::EmbreeScene> bvh;
        if (scene_ && key == geometryKey_) bvh = scene_->bvh();
        scene_.reset();
        scene_ = std::make_unique<TraceScene>(scene, settings, camera, textures, pool, bvh);
        geometryKey_ = key;
        stats.passes.emplace_back("build", scene_->buildMs());
        accumulation_.reset(settings.width, settings.height);
        settings_ = settings;
    }
    Timer timer;
    TraceCounters counters;
    const uint32_t first = uint32_t(accumulation_.samples);
    const uint32_t count =
        uint32_t(passSamples > 0 ? passSamples : settings.trace.samples(settings.method));
    if (settings.method == RenderMethod::Path)
        tracePaths(*scene_, first, count, accumulation_, pool, counters);
    else
        traceRecursive(*scene_, settings.method == RenderMethod::Distributed, first, count,
                       accumulation_, pool, counters);
    stats.passes.emplace_back("trace", timer.elapsedMs());

    Timer resolve;
    if (radiance.width() != settings.width || radiance.height() != settings.height)
        radiance = Image(settings.width, settings.height);
    pool.parallelFor(settings.height, 8, [&](int64_t y0, int64_t y1) {
        for (int64_t y = y0; y < y1; ++y)
            for (int x = 0; x < settings.width; ++x) {
                const Color3f c =
                    accumulation_.mean(size_t(y) * size_t(settings.width) + size_t(x));
                radiance.at(x, int(y)) = {c.x, c.y, c.z, 1.0f};
            }
    });
    stats.passes.emplace_back("average", resolve.elapsedMs());
    stats.samplesPerPixel = accumulation_.samples;
    stats.primaryRays = counters.primary.load();
    stats.secondaryRays = counters.secondary.load();
    stats.shadowRays = counters.shadow.load();
    stats.pathVertices = counters.pathVertices.load();
    stats.memory.emplace_back("bvh", scene_->memoryBytes());
    stats.memory.emplace_back("accumulation", accumulation_.sum.size() * sizeof(double));
}

size_t GlobalRenderer::memoryBytes() const {
    return (scene_ ? scene_->memoryBytes() : 0) + accumulation_.sum.size() * sizeof(double);
}

}  // namespace lucerna::global
