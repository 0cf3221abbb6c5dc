#include "render/debug_views.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <vector>

namespace lucerna {

using pipelines::ColorL;
using pipelines::Fragments;
using pipelines::ObjectVertices;
using pipelines::SceneView;
using pipelines::Vec3L;
using simd::FloatL;

namespace {

struct NormalProgram {
    static constexpr bool kShades = true;
    SceneView view;
    void shade(const Fragments& f, ColorL& out) const {
        Vec3L n = view.normal(f);
        out = {n.x * 0.5f + 0.5f, n.y * 0.5f + 0.5f, n.z * 0.5f + 0.5f, FloatL(1.0f)};
    }
};

// A distinct, stable colour per (object, triangle): a hash of the two ids.
inline Vec3f idColor(uint32_t drawId, uint32_t primitiveId) {
    uint32_t h = drawId * 0x9E3779B1u ^ (primitiveId + 0x7F4A7C15u) * 0x85EBCA77u;
    h ^= h >> 15;
    h *= 0x2C1B3C6Du;
    h ^= h >> 12;
    auto channel = [&](int shift) { return 0.2f + 0.8f * float((h >> shift) & 0xff) / 255.0f; };
    return {channel(0), channel(8), channel(16)};
}

// The shadow-mask view: the visibility of one light (all its prepared samples averaged) per
// pixel, from the frame's shadow technique, with the triangle's geometric normal.
struct ShadowMaskProgram {
    static constexpr bool kShades = true;
    SceneView view;
    const shadows::ShadowProvider* provider;
    std::span<const shading::PreparedLight> samples;  // the light's prepared lights
    int width = 0, height = 0;                        // the frame's (pixel indices)
    // With `reference` (the shadow-error view): red where the provider shadows and the
    // reference lights (false shadow), green for the reverse (false light), grey where they
    // agree (0.75 lit, 0.3 shadowed).
    const shadows::ShadowProvider* reference = nullptr;
    bool penumbra = false;  // the penumbra view's colours (DebugView::Penumbra)

    static FloatL average(const shadows::ShadowProvider* provider,
                          std::span<const shading::PreparedLight> samples, const Vec3L& p,
                          const Vec3L& ng, const simd::MaskL& active, const simd::IntL& pixel) {
        if (samples.empty()) return FloatL(1.0f);
        const size_t n = provider->perSource() ? 1 : samples.size();
        FloatL v(0.0f);
        for (size_t k = 0; k < n; ++k)
            v = v + provider->visibility(p, ng, samples[k], active, pixel);
        return v * (1.0f / float(n));
    }
    // Lanes that some sample lights at all: inside its range and its cone (a spot light's, an
    // area sample's emitting side). Outside them a shadow technique may answer anything (a
    // spot's shadow map covers its cone only).
    simd::MaskL reaches(const Vec3L& p) const {
        simd::MaskL any(false);
        for (const shading::PreparedLight& l : samples) {
            if (l.kind == shading::PreparedLight::Kind::Directional) return !any;
            const Vec3L L = shading::broadcast<FloatL>(l.position) - p;
            const FloatL d2 = shading::dot(L, L);
            const FloatL invD = simd::rsqrt(simd::max(d2, FloatL(1e-12f)));
            any = any || (d2 < FloatL(l.range2) && shading::detail::spotFactor(l, L, invD) > 0.0f);
        }
        return any;
    }

    void shade(const Fragments& f, ColorL& out) const {
        const ObjectVertices& data = view.data(f);
        const Vec3L p = view.attribute(f, data.positions);
        const uint32_t* idx = view.triangle(f);
        const Vec3f a = data.positions[idx[0]], b = data.positions[idx[1]],
                    c = data.positions[idx[2]];
        const Vec3L ng = shading::broadcast<FloatL>(cross(b - a, c - a));
        const simd::IntL pixel = shadows::blockPixels(f.x, f.y, width, height);
        const FloatL v = average(provider, samples, p, ng, f.active, pixel);
        if (penumbra) {  // penumbraColor(v)
            const simd::MaskL lit = v >= 1.0f, umbra = v <= 0.0f;
            const Vec3f l = kPenumbraLitColor, u = kPenumbraUmbraColor;
            out = {simd::select(lit, FloatL(l.x), simd::select(umbra, FloatL(u.x), FloatL(1.0f))),
                   simd::select(lit, FloatL(l.y), simd::select(umbra, FloatL(u.y), v)),
                   simd::select(lit, FloatL(l.z), simd::select(umbra, FloatL(u.z), FloatL(0.0f))),
                   FloatL(1.0f)};
            return;
        }
        if (!reference) {
            out = {v, v, v, FloatL(1.0f)};
            return;
        }
        const FloatL truth = average(reference, samples, p, ng, f.active, pixel);
        const simd::MaskL lit = v >= 0.5f, litTruth = truth >= 0.5f;
        // Where no sample of the light reaches the point, its shadow cannot be wrong.
        const simd::MaskL reached = reaches(p);
        const simd::MaskL falseShadow = reached && !lit && litTruth;
        const simd::MaskL falseLight = reached && lit && !litTruth;
        const auto channel = [&](float Vec3f::*ch) {
            const FloatL grey =
                simd::select(lit, FloatL(kAgreeLitColor.*ch), FloatL(kAgreeShadowedColor.*ch));
            return simd::select(falseShadow, FloatL(kFalseShadowColor.*ch),
                                simd::select(falseLight, FloatL(kFalseLightColor.*ch), grey));
        };
        out = {channel(&Vec3f::x), channel(&Vec3f::y), channel(&Vec3f::z), FloatL(1.0f)};
    }
};

struct PrimitiveIdProgram {
    static constexpr bool kShades = true;
    void shade(const Fragments& f, ColorL& out) const {
        Vec3f c = idColor(f.triangle->drawId, f.triangle->primitiveId);
        out = {FloatL(c.x), FloatL(c.y), FloatL(c.z), FloatL(1.0f)};
    }
};

// Adds one to the red channel per fragment drawn (blend additive): the overdraw count.
struct CountProgram {
    static constexpr bool kShades = true;
    void shade(const Fragments&, ColorL& out) const {
        out = {FloatL(1.0f), FloatL(0.0f), FloatL(0.0f), FloatL(0.0f)};
    }
};

}  // namespace

Vec3f penumbraColor(float v) {
    if (v >= 1.0f) return kPenumbraLitColor;
    if (v <= 0.0f) return kPenumbraUmbraColor;
    return {1.0f, v, 0.0f};
}

Vec3f izbHeat(uint32_t count) {
    if (count == 0) return {0, 0, 0};
    static constexpr Vec3f kStops[] = {
        {0.1f, 0.2f, 0.9f}, {0.1f, 0.8f, 0.3f}, {0.9f, 0.9f, 0.1f}, {0.9f, 0.1f, 0.1f}, {1, 1, 1}};
    static constexpr float kAt[] = {1, 4, 8, 12, 16};
    const float n = float(count);
    if (n >= kAt[4]) return kStops[4];
    int i = 0;
    while (n > kAt[i + 1]) ++i;
    const float t = (n - kAt[i]) / (kAt[i + 1] - kAt[i]);
    return kStops[i] * (1.0f - t) + kStops[i + 1] * t;
}

// Overdraw palette: index = fragments per pixel (0 = none); 8 or more is white.
Vec3f overdrawColor(int count) {
    static constexpr Vec3f kPalette[] = {{0, 0, 0},          {0.1f, 0.2f, 0.9f}, {0.1f, 0.8f, 0.3f},
                                         {0.9f, 0.9f, 0.1f}, {1.0f, 0.5f, 0.0f}, {0.9f, 0.1f, 0.1f},
                                         {0.8f, 0.1f, 0.8f}, {0.6f, 0.6f, 0.6f}};
    if (count < 0) count = 0;
    return count < 8 ? kPalette[count] : Vec3f{1, 1, 1};
}

namespace {

// The geometric views' passes (depth test Less, the draws' cull modes), one per view.
raster::RasterStats drawNormals(const ThreadPool& pool, raster::Rasterizer& rasterizer,
                                const DebugViewInputs& in, raster::Framebuffer& fb) {
    return rasterizer.draw(pool, in.draws, raster::PassState{}, NormalProgram{in.scene}, fb);
}

raster::RasterStats drawPrimitiveIds(const ThreadPool& pool, raster::Rasterizer& rasterizer,
                                     const DebugViewInputs& in, raster::Framebuffer& fb) {
    return rasterizer.draw(pool, in.draws, raster::PassState{}, PrimitiveIdProgram{}, fb);
}

raster::RasterStats drawDepth(const ThreadPool& pool, raster::Rasterizer& rasterizer,
                              const DebugViewInputs& in, raster::Framebuffer& fb) {
    return rasterizer.draw(pool, in.draws, raster::PassState{}, raster::DepthOnlyProgram{}, fb);
}

// Overdraw: the fragments the frame's pipeline shades, counted as it draws them. Its opaque
// pass in its order with depth test Less, each fragment that passes adding one — or, after a
// depth pre-pass, only the visible fragment of each pixel (depth test Equal, packed: one per
// pixel even at exact depth ties, as the pipelines shade) — then the transparent pass, tested
// against the opaque depths and not writing them. The counts sum to the frame's `fragments`.
raster::RasterStats drawOverdraw(const ThreadPool& pool, raster::Rasterizer& rasterizer,
                                 const DebugViewInputs& in, raster::Framebuffer& fb) {
    std::vector<raster::DrawCall> opaque(in.draws.begin(), in.draws.end());
    if (in.opaqueShading.frontToBack)
        pipelines::sortFrontToBack(opaque, in.scene, in.camera.viewFromWorld());
    raster::PassState add;
    add.blend = raster::BlendMode::Additive;
    raster::RasterStats stats;
    if (in.opaqueShading.prepass) {
        rasterizer.draw(pool, opaque, pipelines::prepassState(), raster::DepthOnlyProgram{}, fb);
        raster::PassState visible;
        visible.depthFunc = raster::CompareFunc::Equal;
        visible.depthWrite = false;
        visible.packFragments = true;
        stats = rasterizer.draw(pool, opaque, visible, CountProgram{}, fb);  // writes 1
    } else {
        stats = rasterizer.draw(pool, opaque, add, CountProgram{}, fb);
    }
    if (!in.transparentDraws.empty()) {
        add.depthWrite = false;
        const raster::RasterStats t =
            rasterizer.draw(pool, in.transparentDraws, add, CountProgram{}, fb);
        stats.trianglesIn += t.trianglesIn;
        stats.trianglesSetUp += t.trianglesSetUp;
        stats.fragments += t.fragments;
        stats.setupMs += t.setupMs;
        stats.rasterMs += t.rasterMs;
    }
    return stats;
}

// Depth complexity: every fragment rasterized counts (depth test off, additive blend).
raster::RasterStats drawDepthComplexity(const ThreadPool& pool, raster::Rasterizer& rasterizer,
                                        const DebugViewInputs& in, raster::Framebuffer& fb) {
    raster::PassState state;
    state.depthFunc = raster::CompareFunc::Always;
    state.depthWrite = false;
    state.blend = raster::BlendMode::Additive;
    return rasterizer.draw(pool, in.draws, state, CountProgram{}, fb);
}

// Shadow mask, penumbra and shadow error: the visibility of the view's light, all its prepared
// samples (the frame's prepared lights of that source are consecutive).
raster::RasterStats drawShadowMask(const ThreadPool& pool, raster::Rasterizer& rasterizer,
                                   const DebugViewInputs& in, raster::Framebuffer& fb) {
    auto first = std::find_if(in.lights.begin(), in.lights.end(),
                              [&](const auto& l) { return l.source == in.shadowLight; });
    auto last = std::find_if(first, in.lights.end(),
                             [&](const auto& l) { return l.source != in.shadowLight; });
    const ShadowMaskProgram program{
        in.scene,
        in.shadows.provider(),
        std::span<const shading::PreparedLight>(first, last),
        in.width,
        in.height,
        in.view == DebugView::ShadowError ? in.shadows.reference() : nullptr,
        in.view == DebugView::Penumbra};
    return rasterizer.draw(pool, in.draws, raster::PassState{}, program, fb);
}

// The per-pixel display values, one function per view: pixel(x, y, p) maps the resolved
// colour p of pixel (x, y) to what the view shows.

// Depth view: linear eye depth, normalised over the covered pixels (nearest white, farthest
// dark); the range needs one pass over the depths first.
auto depthPixels(const ThreadPool& pool, const DebugViewInputs& in, const raster::Framebuffer& fb) {
    std::vector<float> depth = fb.resolveDepth(pool);
    float lo = INFINITY, hi = -INFINITY;
    const bool ortho = in.camera.projection == Camera::Projection::Orthographic;
    const float n = in.camera.zNear, f = in.camera.zFar;
    for (float& d : depth) {
        if (d >= 1.0f) {
            d = -1.0f;  // background
        } else if (ortho) {
            d = n + d * (f - n);
        } else {
            d = 2.0f * n * f / (f + n - (2.0f * d - 1.0f) * (f - n));
        }
        if (d >= 0) lo = std::min(lo, d), hi = std::max(hi, d);
    }
    const float span = hi > lo ? hi - lo : 1.0f;
    const size_t width = size_t(in.width);
    return [depth = std::move(depth), lo, span, width](int x, int64_t y, Vec4f& p) {
        const float d = depth[size_t(y) * width + size_t(x)];
        const float v = d >= 0 ? 1.0f - 0.85f * (d - lo) / span : 0.0f;
        p = {v, v, v, 1.0f};
    };
}

// Shadow-map view: the light's first view, its finite depths normalised like the depth view,
// resampled to the image (nearest texel).
auto shadowMapPixels(const DebugViewInputs& in) {
    const shadows::LightView* map = in.shadows.shadowMapView(in.shadowLight);
    float lo = INFINITY, hi = -INFINITY;
    if (map)
        for (float d : map->depth)
            if (d < INFINITY) lo = std::min(lo, d), hi = std::max(hi, d);
    const float span = hi > lo ? hi - lo : 1.0f;
    const int width = in.width, height = in.height;
    return [map, lo, span, width, height](int x, int64_t y, Vec4f& p) {
        float v = 0.0f;
        if (map) {
            const int s = map->size;
            const int mx = std::min(s - 1, int(int64_t(x) * s / width));
            const int my = std::min(s - 1, int(y * s / height));
            const float d = map->depth[size_t(my) * size_t(s) + size_t(mx)];
            v = d < INFINITY ? 1.0f - 0.85f * (d - lo) / span : 0.0f;
        }
        p = {v, v, v, 1.0f};
    };
}

// izb-samples view: the light's grid, its counts resampled to the image (nearest cell).
auto izbSamplePixels(const DebugViewInputs& in) {
    const shadows::IrregularZBuffer::CellCounts* cells = in.shadows.izbCellCounts(in.shadowLight);
    const int width = in.width, height = in.height;
    return [cells, width, height](int x, int64_t y, Vec4f& p) {
        Vec3f c{0, 0, 0};
        if (cells && cells->width > 0) {
            const int cx = std::min(cells->width - 1, int(int64_t(x) * cells->width / width));
            const int cy = std::min(cells->height - 1, int(y * cells->height / height));
            c = izbHeat(cells->counts[size_t(cy) * size_t(cells->width) + size_t(cx)]);
        }
        p = {c.x, c.y, c.z, 1.0f};
    };
}

// Overdraw and depth complexity: the red channel holds the fragment count.
auto overdrawPixels() {
    return [](int, int64_t, Vec4f& p) {
        const Vec3f c = overdrawColor(int(std::lround(p.x)));
        p = {c.x, c.y, c.z, 1.0f};
    };
}

// The other views' frame buffers hold display values already.
auto identityPixels() {
    return [](int, int64_t, Vec4f&) {};
}

// One pass maps every pixel to its view's output and enforces the contract: never NaN or
// infinity in the image, whatever the scene holds.
template <class Pixel>
size_t resolvePixels(const ThreadPool& pool, Frame& frame, const Pixel& pixel) {
    Image& img = frame.image;
    std::atomic<size_t> nonFinite{0};
    pool.parallelFor(img.height(), 16, [&](int64_t rowBegin, int64_t rowEnd) {
        size_t bad = 0;
        for (int64_t y = rowBegin; y < rowEnd; ++y) {
            for (int x = 0; x < img.width(); ++x) {
                Vec4f& p = img.at(x, int(y));
                pixel(x, y, p);
                for (int c = 0; c < 4; ++c)
                    if (!std::isfinite(p[c])) p[c] = 0.0f, ++bad;
            }
            if (frame.wantRgba8) encodeRgba8Row(frame, int(y), 0, img.width());
        }
        nonFinite += bad;
    });
    return nonFinite;
}

}  // namespace

raster::RasterStats drawDebugView(const ThreadPool& pool, raster::Rasterizer& rasterizer,
                                  const DebugViewInputs& in, raster::Framebuffer& fb) {
    switch (in.view) {
        case DebugView::Normal:
            return drawNormals(pool, rasterizer, in, fb);
        case DebugView::PrimitiveId:
            return drawPrimitiveIds(pool, rasterizer, in, fb);
        case DebugView::Depth:
            return drawDepth(pool, rasterizer, in, fb);
        case DebugView::Overdraw:
            return drawOverdraw(pool, rasterizer, in, fb);
        case DebugView::DepthComplexity:
            return drawDepthComplexity(pool, rasterizer, in, fb);
        case DebugView::ShadowMask:
        case DebugView::Penumbra:
        case DebugView::ShadowError:
            return drawShadowMask(pool, rasterizer, in, fb);
        default:
            return {};  // resampled from data (shadow-map, izb-samples) or a pipeline's
    }
}

size_t resolveDebugView(const ThreadPool& pool, const DebugViewInputs& in,
                        const raster::Framebuffer& fb, Frame& frame) {
    fb.resolveColor(pool, frame.image);
    switch (in.view) {
        case DebugView::Depth:
            return resolvePixels(pool, frame, depthPixels(pool, in, fb));
        case DebugView::ShadowMap:
            return resolvePixels(pool, frame, shadowMapPixels(in));
        case DebugView::IzbSamples:
            return resolvePixels(pool, frame, izbSamplePixels(in));
        case DebugView::Overdraw:
        case DebugView::DepthComplexity:
            return resolvePixels(pool, frame, overdrawPixels());
        default:
            return resolvePixels(pool, frame, identityPixels());
    }
}

void encodeRgba8Row(Frame& frame, int y, int x0, int count) {
    const size_t width = size_t(frame.image.width());
    encode8(&frame.image.at(x0, y), size_t(count), frame.encoding,
            frame.rgba8.data() + (size_t(y) * width + size_t(x0)) * 4);
}

}  // namespace lucerna
