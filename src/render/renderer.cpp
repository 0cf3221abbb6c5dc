#include "render/renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <functional>
#include <new>

#include "core/error.h"
#include "core/memory_budget.h"
#include "core/parallel.h"
#include "core/timer.h"
#include "global/global_renderer.h"
#include "pipelines/pipelines.h"
#include "pipelines/vertex_lighting.h"
#include "raster/rasterizer.h"
#include "raster/vertex_stage.h"
#include "render/debug_views.h"
#include "render/legend.h"
#include "render/memory_estimate.h"
#include "shading/tonemap.h"
#include "shadows/shadows.h"

namespace lucerna {

namespace {

// Identifies a texture's pixels, so the mip chains are rebuilt only when a texture changes.
struct TextureKey {
    const void* pixels = nullptr;
    int width = 0, height = 0;
    uint64_t checksum = 0;  // of up to 256 evenly spaced texels: catches edits in place
    bool operator==(const TextureKey&) const = default;
};

TextureKey keyOf(const TexelImage& texels) {
    if (texels.is8Bit()) {
        // 8-bit texels are immutable and the chain built from them holds a reference to them,
        // so no other texels can take their address while the key is in use.
        return {texels.rgba8(), texels.width(), texels.height(), uint64_t(texels.colourEncoding())};
    }
    const Image& image = texels.floats();
    TextureKey k{image.pixels().data(), image.width(), image.height(), 0};
    const size_t n = image.pixels().size();
    const size_t step = std::max<size_t>(1, n / 256);
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < n; i += step) {
        const Vec4f& t = image.pixels()[i];
        for (int c = 0; c < 4; ++c) {
            const float value = t[c];
            uint32_t bits;
            std::memcpy(&bits, &value, sizeof bits);
            h = (h ^ bits) * 1099511628211ull;
        }
    }
    k.checksum = h;
    return k;
}

// The camera the frame renders from: RenderSettings::camera, or the scene's active one.
const Camera& frameCamera(const Scene& scene, const RenderSettings& settings) {
    const int index = settings.camera >= 0 ? settings.camera : scene.activeCamera;
    if (index < 0 || size_t(index) >= scene.cameras.size())
        fail("camera {} does not exist: the scene has {} camera(s)", index, scene.cameras.size());
    return scene.cameras[size_t(index)];
}

}  // namespace

struct Renderer::Impl {
    ThreadPool pool;
    raster::Rasterizer rasterizer;
    raster::Framebuffer framebuffer;
    raster::VertexStage vertexStage;
    std::vector<shading::MipTexture> textures;  // the scene's, with their mip chains
    std::vector<TextureKey> textureKeys;
    pipelines::Pipelines pipelines;  // one of each, so their buffers live from frame to frame
    shadows::Shadows shadows;        // one of each technique, their data kept between frames
    global::GlobalRenderer global;   // the ray-traced methods, their image kept for progression

    explicit Impl(int threads) : pool(threads) {}

    // Builds the mip chains of textures that are new or changed since the last frame.
    void updateTextures(const Scene& scene) {
        textures.resize(scene.textures.size());
        textureKeys.resize(scene.textures.size());
        pool.parallelFor(int64_t(scene.textures.size()), 1, [&](int64_t b, int64_t e) {
            for (int64_t i = b; i < e; ++i) {
                const TextureKey key = keyOf(scene.textures[size_t(i)].image);
                if (key == textureKeys[size_t(i)] && key.pixels) continue;
                textures[size_t(i)] = shading::MipTexture(scene.textures[size_t(i)].image);
                textureKeys[size_t(i)] = key;
            }
        });
    }

    // The geometric and shadow views: one pass of the whole scene, the same in every pipeline.
    void renderDebugView(const DebugViewInputs& in, FrameStats& stats) {
        const raster::RasterStats rs = drawDebugView(pool, rasterizer, in, framebuffer);
        stats.passes.emplace_back("geometry", rs.setupMs);
        stats.passes.emplace_back("raster", rs.rasterMs);
        stats.trianglesIn = rs.trianglesIn;
        stats.trianglesRasterized = rs.trianglesSetUp;
        stats.fragments = rs.fragments;
    }

    // The colour views' resolve: exposure and tone curve (linear RGB, before the output
    // encoding) and the image's contract, on each tile's planes as it is resolved; the viewer's
    // 8-bit rows are encoded right after, while they are in cache. Returns the non-finite
    // channels set to 0.
    size_t resolveShaded(const RenderSettings& settings, Frame& frame) {
        std::atomic<size_t> nonFinite{0};
        const float exposure = shading::exposureScale(settings.exposure);
        const auto toneMapped = [&](const float* const src[4], float* const dst[4], int count) {
            if (const size_t bad =
                    shading::toneMapPlanes(settings.toneMap, src, dst, count, exposure))
                nonFinite += bad;
        };
        const auto encodeRow = [&](int y, int x0, int count) {
            encodeRgba8Row(frame, y, x0, count);
        };
        framebuffer.resolveColor(
            pool, frame.image, toneMapped,
            frame.wantRgba8 ? std::function<void(int, int, int)>(encodeRow) : nullptr);
        return nonFinite;
    }
};

Renderer::Renderer(int threads) : impl_(std::make_unique<Impl>(threads)) {}
Renderer::~Renderer() = default;

int Renderer::threadCount() const {
    return impl_->pool.threadCount();
}

Frame Renderer::render(const Scene& scene, const RenderSettings& settings) {
    Frame frame;
    render(scene, settings, frame);
    return frame;
}

// The frame flow of DESIGN §3; the table of debug views (scene/debug_view.h) says which stages
// a view needs.
void Renderer::render(const Scene& scene, const RenderSettings& settings, Frame& frame) {
    settings.validate();
    checkMemoryBudget(scene, settings);
    try {
        renderFrame(scene, settings, frame);
    } catch (const std::bad_alloc&) {
        const MemoryEstimate e = estimateMemory(scene, settings);
        fail("out of memory rendering a {}×{} frame (estimated {}, the largest part {} for {})",
             settings.width, settings.height, memory::formatBytes(e.total()),
             memory::formatBytes(e.largest()->bytes), e.largest()->what);
    }
}

// The ray-traced methods: the tracer's mean radiance, then exposure, tone curve and encoding.
void Renderer::renderTraced(const Scene& scene, const RenderSettings& settings, Frame& frame) {
    Impl& r = *impl_;
    Timer frameTimer;
    frame.stats = {};
    FrameStats& stats = frame.stats;
    stats.threads = r.pool.threadCount();
    stats.pixels = size_t(settings.width) * size_t(settings.height);
    r.updateTextures(scene);
    const Camera& camera = frameCamera(scene, settings);
    camera.validate(std::string("--method ") + toString(settings.method));
    r.global.render(scene, settings, camera, r.textures, r.pool, frame.accumulate,
                    frame.passSamples, frame.radiance, stats);
    Timer resolveTimer;
    frame.encoding = settings.encoding;
    if (frame.image.width() != settings.width || frame.image.height() != settings.height)
        frame.image = Image(settings.width, settings.height);
    if (frame.wantRgba8) frame.rgba8.resize(stats.pixels * 4);
    const float exposure = shading::exposureScale(settings.exposure);
    std::atomic<size_t> nonFinite{0};
    r.pool.parallelFor(settings.height, 8, [&](int64_t y0, int64_t y1) {
        size_t bad = 0;
        for (int64_t y = y0; y < y1; ++y) {
            for (int x = 0; x < settings.width; ++x) {
                const Vec4f& in = frame.radiance.at(x, int(y));
                Color3f c{in.x, in.y, in.z};
                for (int k = 0; k < 3; ++k)
                    if (!std::isfinite(c[k])) c[k] = 0, ++bad;
                const Color3f t = shading::toneMap(settings.toneMap, c, exposure);
                frame.image.at(x, int(y)) = {t.x, t.y, t.z, 1.0f};
            }
            if (frame.wantRgba8) encodeRgba8Row(frame, int(y), 0, settings.width);
        }
        nonFinite += bad;
    });
    stats.nonFiniteValues = nonFinite;
    stats.passes.emplace_back("resolve", resolveTimer.elapsedMs());
    stats.frameMs = frameTimer.elapsedMs();
}

void Renderer::renderFrame(const Scene& scene, const RenderSettings& settings, Frame& frame) {
    if (settings.method != RenderMethod::Raster) return renderTraced(scene, settings, frame);
    Impl& r = *impl_;
    frame.radiance = Image();
    Timer frameTimer;
    frame.stats = {};
    FrameStats& stats = frame.stats;
    stats.threads = r.pool.threadCount();
    stats.pixels = size_t(settings.width) * size_t(settings.height);
    const DebugViewInfo& view = debugViewInfo(settings.view);

    // Scene → view: the camera's matrices, the prepared lights, the shading context.
    const Camera& camera = frameCamera(scene, settings);
    const float aspect = float(settings.width) / float(settings.height);
    const Mat4f clipFromWorld = camera.clipFromWorld(aspect);
    std::vector<shading::PreparedLight> lights;
    if (view.lights)
        lights = shading::prepareLights(scene.lights, settings.shadowOptions.areaSamples);
    if (view.textures) r.updateTextures(scene);
    pipelines::ShadingContext ctx =
        pipelines::shadingContext(scene, settings, camera, lights, r.textures);

    // Vertex stage, shadows (which need the camera's view for the screen-space techniques),
    // then the lit vertices of Gouraud and flat shading (which need the shadows).
    Timer vertexTimer;
    // The overdraw view counts the transparent pass apart, as the pipelines draw it.
    const bool blendTransparent = view.pipeline || settings.view == DebugView::Overdraw;
    r.vertexStage.run(r.pool, {scene, camera, clipFromWorld, view.worldVertices, blendTransparent});
    stats.objectsCulled = r.vertexStage.stats.objectsCulled;
    stats.trianglesCulled = r.vertexStage.stats.trianglesCulled;
    double vertexMs = vertexTimer.elapsedMs();
    if (const std::optional<double> shadowMs =
            r.shadows.build({scene, settings, r.pool, r.rasterizer, clipFromWorld, r.vertexStage}))
        stats.passes.emplace_back("shadows", *shadowMs);
    ctx.shadows = r.shadows.provider();
    if (view.lighting) {
        Timer lightingTimer;
        pipelines::lightVertices(r.pool, scene, settings, ctx, r.vertexStage.visibleObjects(),
                                 r.vertexStage.vertices);
        vertexMs += lightingTimer.elapsedMs();
    }
    stats.passes.emplace_back("vertex", vertexMs);

    Timer clearTimer;
    r.framebuffer.resize(settings.width, settings.height);
    const Color3f bg = view.background ? scene.background : Color3f{0};
    r.framebuffer.clear(r.pool, {bg.x, bg.y, bg.z, 1.0f});
    stats.passes.emplace_back("clear", clearTimer.elapsedMs());

    // The pipeline, or the debug view's own pass.
    const pipelines::SceneView sceneView{&scene, &r.vertexStage.vertices};
    const DebugViewInputs debug{settings.view,
                                sceneView,
                                r.vertexStage.draws,
                                lights,
                                r.shadows,
                                r.shadows.viewLight(scene, settings.shadowOptions.debugLight),
                                camera,
                                settings.width,
                                settings.height,
                                r.vertexStage.transparentDraws,
                                r.pipelines.opaqueShading(settings)};
    if (view.pipeline) {
        pipelines::PassLog log(stats);
        pipelines::PipelineContext fc{scene,
                                      settings,
                                      camera,
                                      clipFromWorld,
                                      ctx.viewFromWorld,
                                      camera.clipFromView(aspect),
                                      ctx,
                                      sceneView,
                                      r.vertexStage.draws,
                                      r.vertexStage.transparentDraws,
                                      r.pool,
                                      r.rasterizer,
                                      r.framebuffer,
                                      log};
        r.pipelines.render(settings.pipeline, fc);  // its passes log into stats
    } else {
        r.renderDebugView(debug, stats);
    }
    stats.memory.emplace_back("framebuffer", r.framebuffer.memoryBytes());
    r.shadows.addMemory(stats.memory);
    stats.shadowFallbackLanes = r.shadows.fallbackLanes();

    // Resolve: colour views tone-mapped for the settings' encoding; the other views' display
    // values stored unencoded (Encoding::Linear).
    Timer resolveTimer;
    const bool encoded = view.encoding == ViewEncoding::Settings;
    frame.encoding = encoded ? settings.encoding : Encoding::Linear;
    if (frame.wantRgba8) frame.rgba8.resize(stats.pixels * 4);
    stats.nonFiniteValues = encoded ? r.resolveShaded(settings, frame)
                                    : resolveDebugView(r.pool, debug, r.framebuffer, frame);
    stats.passes.emplace_back("resolve", resolveTimer.elapsedMs());
    // The colour key of a palette-coded view, drawn into the finished image.
    if (settings.legend && hasLegend(settings.view)) {
        Timer legendTimer;
        if (const std::optional<Legend> legend = legendFor(settings.view, settings, stats))
            drawLegend(*legend, frame);
        stats.passes.emplace_back("legend", legendTimer.elapsedMs());
    }
    stats.frameMs = frameTimer.elapsedMs();
}

}  // namespace lucerna
