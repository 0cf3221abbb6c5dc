// What a pipeline receives for one frame (DESIGN §3): the scene and settings, the camera's
// matrices, the vertex stage's output (SceneView), the draw lists, the prepared lights in the
// ShadingContext, and the machinery it renders with (thread pool, raster core, frame buffer).
// The Renderer (src/render) builds it, hands it to the selected pipeline, then resolves the
// frame buffer. Pipelines differ only in which points and which lights they give the
// illumination model: everything else is here, shared.
#pragma once

#include <algorithm>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/frame_stats.h"
#include "core/parallel.h"
#include "pipelines/light_culling.h"
#include "pipelines/lit_program.h"
#include "raster/rasterizer.h"
#include "scene/render_settings.h"
#include "scene/scene.h"

namespace lucerna::pipelines {

// The frame's statistics (FrameStats) as a pipeline's passes write them: each pass's time
// (repeated names merged among the pipeline's own passes), the memory it holds, the triangle
// and fragment counts of the passes that shade, and the light lists' statistics.
class PassLog {
public:
    explicit PassLog(FrameStats& stats)
        : memory(stats.memory), stats_(stats), firstPass_(stats.passes.size()) {}

    std::vector<std::pair<std::string, size_t>>& memory;  // name → bytes (FrameStats::memory)

    void add(const std::string& name, double ms) {
        for (size_t i = firstPass_; i < stats_.passes.size(); ++i)
            if (stats_.passes[i].first == name) {
                stats_.passes[i].second += ms;
                return;
            }
        stats_.passes.emplace_back(name, ms);
    }
    // A raster pass's time under `name`; the triangle and fragment counts are those of passes
    // that shade (a depth pre-pass rasterizes the same triangles).
    void record(const std::string& name, const raster::RasterStats& s, bool shades) {
        add(name, s.setupMs + s.rasterMs);
        if (shades) {
            stats_.trianglesIn += s.trianglesIn;
            stats_.trianglesRasterized += s.trianglesSetUp;
            stats_.fragments += s.fragments;
        }
    }
    // Forward+ and clustered: lights per tile or cluster.
    void lightLists(const LightListStats& s) {
        stats_.lightListCell = s.cell;
        stats_.lightListCells = s.cells;
        stats_.lightsPerCellMean = s.mean;
        stats_.lightsPerCellMax = s.max;
    }

private:
    FrameStats& stats_;
    size_t firstPass_;  // the pipeline's first pass in stats_.passes
};

struct PipelineContext {
    const Scene& scene;
    const RenderSettings& settings;
    const Camera& camera;
    Mat4f clipFromWorld, viewFromWorld, clipFromView;
    const ShadingContext& shading;  // all lights, prepared; the view, fog, textures
    SceneView view;
    std::span<const raster::DrawCall> opaque;       // scene order
    std::span<const raster::DrawCall> transparent;  // sorted far to near
    const ThreadPool& pool;
    raster::Rasterizer& rasterizer;
    raster::Framebuffer& framebuffer;
    PassLog& log;

    // Runs one raster pass of `draws` and logs it under `name` (PassLog::record).
    template <raster::FragmentProgram P>
    void pass(const std::string& name, std::span<const raster::DrawCall> draws,
              const raster::PassState& state, const P& program) {
        if (draws.empty()) return;
        log.record(name, rasterizer.draw(pool, draws, state, program, framebuffer), P::kShades);
    }
};

// Sorts draws nearest first by the view depth of their objects' bounds' centres (ties keep
// their order): forward shading's --front-to-back, and the overdraw view drawing as it does.
inline void sortFrontToBack(std::vector<raster::DrawCall>& draws, const SceneView& view,
                            const Mat4f& viewFromWorld) {
    const auto depth = [&](const raster::DrawCall& d) {
        return -viewFromWorld.point(view.worldBounds(d.drawId).center()).z;
    };
    std::vector<std::pair<float, raster::DrawCall>> keyed;
    keyed.reserve(draws.size());
    for (const raster::DrawCall& d : draws) keyed.emplace_back(depth(d), d);
    std::stable_sort(keyed.begin(), keyed.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (size_t i = 0; i < draws.size(); ++i) draws[i] = keyed[i].second;
}

// (PipelineContext continued) A depth pre-pass and then the shading pass of the fragments it
// found visible, over the same draws (Forward+, clustered, forward's --depth-prepass). The
// pre-pass sets the triangles up once and keeps them (the shading pass sets up nothing):
// depthPrepass returns the handle (raster::RetainedPass) that shadeVisible takes. By
// default it also keeps, per pixel, the triangle its depth came from, and the shading pass
// shades those (Rasterizer::prepassVisible, shadeVisible: no second walk over the triangles);
// with RenderSettings::rasterizeTwice the shading pass rasterizes the objects again with depth
// test Equal, as a GPU runs Forward+. The same image either way, and the same as forward and
// deferred shading's single pass with depth test Less: at exact depth ties (coplanar triangles)
// the pre-pass keeps the first drawn fragment, and so does the packed Equal pass
// (PassState::packFragments).
inline raster::PassState prepassState() {
    raster::PassState s;
    s.depthFunc = raster::CompareFunc::Less;
    return s;
}
// `onlyPass`: no shading pass follows (the light heat map), so the pre-pass's triangle and
// fragment counts are the frame's.
inline raster::RetainedPass depthPrepass(PipelineContext& frame, const std::string& name,
                                         std::span<const raster::DrawCall> draws,
                                         bool onlyPass = false) {
    raster::RetainedPass kept;
    if (draws.empty()) return kept;
    raster::Rasterizer& r = frame.rasterizer;
    frame.log.record(
        name,
        frame.settings.rasterizeTwice
            ? r.drawRetained(frame.pool, draws, prepassState(), raster::DepthOnlyProgram{},
                             frame.framebuffer, kept)
            : r.prepassVisible(frame.pool, draws, prepassState(), frame.framebuffer, kept),
        onlyPass);
    if (!frame.settings.rasterizeTwice)
        frame.log.memory.emplace_back("visibility", r.visibilityBytes());
    return kept;
}
template <raster::FragmentProgram P>
void shadeVisible(PipelineContext& frame, const raster::RetainedPass& prepass,
                  const std::string& name, std::span<const raster::DrawCall> draws,
                  const P& program) {
    if (draws.empty()) return;
    raster::Rasterizer& r = frame.rasterizer;
    raster::PassState equal;
    equal.depthFunc = raster::CompareFunc::Equal;
    equal.depthWrite = false;
    equal.packFragments = true;  // one fragment per pixel: shaded in full packs
    frame.log.record(name,
                     frame.settings.rasterizeTwice
                         ? r.redraw(frame.pool, prepass, draws, equal, program, frame.framebuffer)
                         : r.shadeVisible(frame.pool, prepass, draws, program, frame.framebuffer),
                     P::kShades);
}

// The state of the transparent pass in every pipeline: blended over what is behind, depth-tested
// against the opaque scene but not written.
inline raster::PassState blendedState() {
    raster::PassState s;
    s.depthWrite = false;
    s.blend = raster::BlendMode::Alpha;
    return s;
}

// Instantiates LitProgram for the settings' shading frequency and calls fn(program).
template <class Lights, class Fn>
void withLitProgram(const PipelineContext& frame, const Lights& lights, Fn&& fn) {
    switch (frame.settings.shading) {
        case ShadingMode::Phong:
            fn(LitProgram<ShadingMode::Phong, Lights>{frame.view, &frame.shading, &lights});
            break;
        case ShadingMode::Gouraud:
            fn(LitProgram<ShadingMode::Gouraud, Lights>{frame.view, &frame.shading, &lights});
            break;
        case ShadingMode::Flat:
            fn(LitProgram<ShadingMode::Flat, Lights>{frame.view, &frame.shading, &lights});
            break;
    }
}

}  // namespace lucerna::pipelines
