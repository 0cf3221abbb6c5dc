// Forward rendering (the lecture's "forward rendering"): every object is
// rasterized and shaded as it is drawn; each fragment evaluates the lights that can reach its
// object. `--pipeline forward` (the default).
//
// Light selection: with `cullLightsPerObject` (default) each object gets the lights whose
// sphere of influence (position, range) touches its world bounds, plus every light of infinite
// range and every directional light; without it, all lights. A light contributes exactly 0
// beyond its range (illumination.h), so both give the same image bit for bit: the cull only
// saves work, and it is where forward's cost for many small lights goes from objects × pixels ×
// lights to objects × pixels × (lights near each object).
//
// Overdraw: a fragment shaded and then hidden by a nearer one was shaded in vain; forward pays
// overdraw × lights per pixel. Two classic remedies, both options:
//  - `sortFrontToBack`: opaque objects drawn in order of the view depth of their bounds'
//    centre, nearest first, so early z rejects more of what lies behind;
//  - `depthPrepass`: a depth-only pass first, then the shading pass of the visible fragments
//    only (depthPrepass/shadeVisible in pipeline_context.h): every pixel is shaded exactly once,
//    for the price of a depth pass (and of rasterizing twice, with depth test EQUAL and no depth
//    writes, with RenderSettings::rasterizeTwice, as a GPU runs it).
// Transparent objects come last, sorted far to near, blended (PipelineContext::transparent).
//
// Cost: the shading pass runs the kernel for (fragments that pass early z) × (lights of the
// object). Memory: per-object light lists, sizeof(PreparedLight) × the total of the lists.
#include "pipelines/forward.h"

#include <algorithm>

#include "core/timer.h"

namespace lucerna::pipelines {

namespace {

// Squared distance from p to the box (0 inside).
float distance2(const Bounds3f& b, Vec3f p) {
    float d2 = 0.0f;
    for (int i = 0; i < 3; ++i) {
        const float v = p[i] < b.lo[i] ? b.lo[i] - p[i] : p[i] > b.hi[i] ? p[i] - b.hi[i] : 0.0f;
        d2 += v * v;
    }
    return d2;
}

}  // namespace

bool reachesBounds(const shading::PreparedLight& light, const Bounds3f& bounds) {
    if (light.kind == shading::PreparedLight::Kind::Directional || !light.rangeLimited())
        return true;
    return distance2(bounds, light.position) < light.range2;
}

void ForwardPipeline::render(PipelineContext& frame) {
    const std::span<const shading::PreparedLight> all = frame.shading.lights;
    const RenderSettings::ForwardOptions& opt = frame.settings.forward;

    // Per-object light lists (the Gouraud and flat vertex stage has lit with all lights).
    Timer cullTimer;
    const size_t objects = frame.scene.objects.size();
    lists_.resize(objects);
    frame.pool.parallelFor(int64_t(objects), 4, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) {
            std::vector<shading::PreparedLight>& list = lists_[size_t(i)];
            list.clear();
            const Bounds3f bounds = frame.view.worldBounds(uint32_t(i));
            for (const shading::PreparedLight& l : all)
                if (!opt.cullLightsPerObject || reachesBounds(l, bounds)) list.push_back(l);
        }
    });
    size_t listBytes = 0;
    for (const auto& l : lists_) listBytes += l.size() * sizeof(shading::PreparedLight);
    frame.log.add("culling", cullTimer.elapsedMs());
    frame.log.memory.emplace_back("light lists", listBytes);

    // Opaque draw order.
    std::span<const raster::DrawCall> opaque = frame.opaque;
    if (opt.sortFrontToBack) {
        sorted_.assign(frame.opaque.begin(), frame.opaque.end());
        sortFrontToBack(sorted_, frame.view, frame.viewFromWorld);
        opaque = sorted_;
    }

    raster::RetainedPass prepass;
    if (opt.depthPrepass) prepass = depthPrepass(frame, "depth prepass", opaque);
    const ObjectLightLists lights{&lists_};
    withLitProgram(frame, lights, [&](const auto& program) {
        if (opt.depthPrepass)
            shadeVisible(frame, prepass, "lighting", opaque, program);
        else
            frame.pass("lighting", opaque, raster::PassState{}, program);
        frame.pass("transparent", frame.transparent, blendedState(), program);
    });
}

}  // namespace lucerna::pipelines
