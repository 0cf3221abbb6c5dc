#include "render/renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <span>

#include "core/error.h"
#include "core/parallel.h"
#include "core/timer.h"
#include "raster/rasterizer.h"
#include "pipelines/pipelines.h"
#include "shadows/irregular_zbuffer.h"
#include "shadows/raytraced.h"
#include "shadows/screen_shadows.h"
#include "shadows/shadow_map.h"
#include "shading/tonemap.h"

namespace lucerna {

using pipelines::ColorL;
using pipelines::Fragments;
using pipelines::ObjectVertices;
using pipelines::SceneView;
using pipelines::Vec3L;
using simd::FloatL;

namespace {

// Lights `count` surface points of one material in packs of 16 (the vertex stage of Gouraud
// and flat shading): fetch(i, p, n) gives point i's world position and normal. Writes the sums
// the view shows to `colors`; with `split` (a textured material, see lit_program.h) `colors`
// gets ambient + diffuse and `specular` the specular sum, emission is left to the fragments.
template <class Fetch>
void litPoints(const ThreadPool& pool, size_t count, const Material& m,
               const pipelines::ShadingContext& ctx, const Fetch& fetch, bool split,
               std::vector<Color3f>& colors, std::vector<Color3f>& specular) {
    colors.resize(count);
    specular.resize(split ? count : 0);
    const pipelines::TermSelection& sel = ctx.terms;
    const int64_t packs = int64_t((count + simd::kLanes - 1) / simd::kLanes);
    pool.parallelFor(packs, 64, [&](int64_t begin, int64_t end) {
        for (int64_t pack = begin; pack < end; ++pack) {
            const size_t base = size_t(pack) * simd::kLanes;
            Vec3f p[simd::kLanes], n[simd::kLanes];
            for (int i = 0; i < simd::kLanes; ++i)
                fetch(std::min(base + size_t(i), count - 1), p[i], n[i]);
            auto lanes = [&](const Vec3f* v) {
                return pipelines::Vec3L{FloatL([&](auto i) { return v[i].x; }),
                                     FloatL([&](auto i) { return v[i].y; }),
                                     FloatL([&](auto i) { return v[i].z; })};
            };
            const FloatL laneIndex([](auto i) { return float(i); });
            const simd::MaskL active = laneIndex < float(count - base);
            const pipelines::Vec3L lp = lanes(p), ln = lanes(n);
            const shading::SurfaceT<FloatL> surf = pipelines::surface(m, lp, ln, ctx);
            // Gouraud and flat: shadows at the lit points (vertices with their normals, or
            // centroids with the face normal), interpolated or held like the colours.
            const shading::ShadeTerms<FloatL> t =
                ctx.shadows ? shading::shade(surf, ctx.sceneAmbient, ctx.lights, ctx.specular,
                                             active, shading::LightLoop::Interleaved4,
                                             shadows::PackShadow{ctx.shadows, ctx.lights, &lp,
                                                                 &ln, active})
                            : shading::shade(surf, ctx.sceneAmbient, ctx.lights, ctx.specular,
                                             active);
            const FloatL zero(0.0f);
            pipelines::Vec3L c{zero, zero, zero}, s{zero, zero, zero};
            if (split) {
                if (sel.ambient) c = c + t.ambient;
                if (sel.diffuse) c = c + t.diffuse;
                if (sel.specular) s = t.specular;
            } else {
                c = ctx.selected(t);
            }
            for (int i = 0; i < simd::kLanes && base + size_t(i) < count; ++i) {
                colors[base + size_t(i)] = {c.x[i], c.y[i], c.z[i]};
                if (split) specular[base + size_t(i)] = {s.x[i], s.y[i], s.z[i]};
            }
        }
    });
}

// Identifies a texture's pixels, so the mip chains are rebuilt only when a texture changes.
struct TextureKey {
    const void* pixels = nullptr;
    int width = 0, height = 0;
    uint64_t checksum = 0;  // of up to 256 evenly spaced texels: catches edits in place
    bool operator==(const TextureKey&) const = default;
};

TextureKey keyOf(const Image& image) {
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
    int width = 0, height = 0;                         // the frame's (pixel indices)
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
    void shade(const Fragments& f, ColorL& out) const {
        const ObjectVertices& data = view.data(f);
        const Vec3L p = view.attribute(f, data.positions);
        const uint32_t* idx = view.triangle(f);
        const Vec3f a = data.positions[idx[0]], b = data.positions[idx[1]],
                    c = data.positions[idx[2]];
        const Vec3L ng = shading::broadcast<FloatL>(cross(b - a, c - a));
        const simd::IntL pixel = shadows::blockPixels(f.x, f.y, width, height);
        const FloatL v = average(provider, samples, p, ng, f.active, pixel);
        if (penumbra) {
            const simd::MaskL lit = v >= 1.0f, umbra = v <= 0.0f;
            out = {simd::select(lit, FloatL(0.8f), simd::select(umbra, FloatL(0.1f), FloatL(1.0f))),
                   simd::select(lit, FloatL(0.8f), simd::select(umbra, FloatL(0.1f), v)),
                   simd::select(lit, FloatL(0.8f), simd::select(umbra, FloatL(0.35f), FloatL(0.0f))),
                   FloatL(1.0f)};
            return;
        }
        if (!reference) {
            out = {v, v, v, FloatL(1.0f)};
            return;
        }
        const FloatL truth = average(reference, samples, p, ng, f.active, pixel);
        const simd::MaskL lit = v >= 0.5f, litTruth = truth >= 0.5f;
        const simd::MaskL falseShadow = !lit && litTruth, falseLight = lit && !litTruth;
        const FloatL grey = simd::select(lit, FloatL(0.75f), FloatL(0.3f));
        out = {simd::select(falseShadow, FloatL(1.0f),
                            simd::select(falseLight, FloatL(0.0f), grey)),
               simd::select(falseLight, FloatL(1.0f),
                            simd::select(falseShadow, FloatL(0.0f), grey)),
               simd::select(falseShadow || falseLight, FloatL(0.0f), grey), FloatL(1.0f)};
    }
};

struct PrimitiveIdProgram {
    static constexpr bool kShades = true;
    void shade(const Fragments& f, ColorL& out) const {
        Vec3f c = idColor(f.triangle->drawId, f.triangle->primitiveId);
        out = {FloatL(c.x), FloatL(c.y), FloatL(c.z), FloatL(1.0f)};
    }
};

// Adds one to the red channel per covered fragment (depth test off): the overdraw count.
struct CountProgram {
    static constexpr bool kShades = true;
    void shade(const Fragments&, ColorL& out) const {
        out = {FloatL(1.0f), FloatL(0.0f), FloatL(0.0f), FloatL(0.0f)};
    }
};

// The izb-samples palette: 0 black, then blue (1) → green (4) → yellow (8) → red (12) →
// white (16 or more), linear in between.
Vec3f izbHeat(uint32_t count) {
    if (count == 0) return {0, 0, 0};
    static constexpr Vec3f kStops[] = {{0.1f, 0.2f, 0.9f}, {0.1f, 0.8f, 0.3f},
                                       {0.9f, 0.9f, 0.1f}, {0.9f, 0.1f, 0.1f}, {1, 1, 1}};
    static constexpr float kAt[] = {1, 4, 8, 12, 16};
    const float n = float(count);
    if (n >= kAt[4]) return kStops[4];
    int i = 0;
    while (n > kAt[i + 1]) ++i;
    const float t = (n - kAt[i]) / (kAt[i + 1] - kAt[i]);
    return kStops[i] * (1.0f - t) + kStops[i + 1] * t;
}

// True when every corner of `b` lies outside the same plane of the clip volume
// (−w ≤ x, y, z ≤ w): nothing of it can be seen. Conservative: a box beside a corner of the
// frustum, outside no single plane, is kept.
bool outsideViewVolume(const Mat4f& clipFromWorld, const Bounds3f& b) {
    if (b.empty()) return true;
    unsigned all = 0x3f;  // bit k: every corner so far is outside plane k
    for (int c = 0; c < 8 && all; ++c) {
        const Vec3f p = b.corner(c);
        const Vec4f q = clipFromWorld * Vec4f{p.x, p.y, p.z, 1.0f};
        const unsigned out = unsigned(q.x < -q.w) | unsigned(q.x > q.w) << 1 |
                             unsigned(q.y < -q.w) << 2 | unsigned(q.y > q.w) << 3 |
                             unsigned(q.z < -q.w) << 4 | unsigned(q.z > q.w) << 5;
        all &= out;
    }
    return all != 0;
}

// One object's share of the vertex stage: its vertices are [begin, end) of the frame's.
struct VertexJob {
    size_t object;
    Mat4f clipFromObject, normalMatrix;
    size_t begin, end;
};

// World-space positions and unit normals of vertices [b, e) of one object (normals (0, 0, 1)
// where the mesh has none), FloatH::size() vertices at a time, the last group padded: every
// vertex gets the same arithmetic wherever the parallel loop cuts the range (the scalar
// division and square root per vertex were the vertex stage's cost).
void worldPositionsAndNormals(const Mat4f& w, const Mat4f& nm, const Mesh& mesh, size_t b, size_t e,
                              ObjectVertices& ov) {
    using simd::FloatH;
    constexpr size_t kW = FloatH::size();
    const bool hasNormals = mesh.normals.size() == mesh.positions.size();
    for (size_t v = b; v < e; v += kW) {
        const size_t n = std::min(kW, e - v);
        const auto at = [&](const std::vector<Vec3f>& a, size_t i) {
            return a[v + std::min(i, n - 1)];  // the padding repeats the last vertex
        };
        const FloatH px([&](auto i) { return at(mesh.positions, i).x; }),
            py([&](auto i) { return at(mesh.positions, i).y; }),
            pz([&](auto i) { return at(mesh.positions, i).z; });
        const FloatH wx = w.m[0][0] * px + w.m[0][1] * py + w.m[0][2] * pz + w.m[0][3];
        const FloatH wy = w.m[1][0] * px + w.m[1][1] * py + w.m[1][2] * pz + w.m[1][3];
        const FloatH wz = w.m[2][0] * px + w.m[2][1] * py + w.m[2][2] * pz + w.m[2][3];
        FloatH qx(0.0f), qy(0.0f), qz(1.0f);
        if (hasNormals) {
            qx = FloatH([&](auto i) { return at(mesh.normals, i).x; });
            qy = FloatH([&](auto i) { return at(mesh.normals, i).y; });
            qz = FloatH([&](auto i) { return at(mesh.normals, i).z; });
        }
        FloatH nx = nm.m[0][0] * qx + nm.m[0][1] * qy + nm.m[0][2] * qz;
        FloatH ny = nm.m[1][0] * qx + nm.m[1][1] * qy + nm.m[1][2] * qz;
        FloatH nz = nm.m[2][0] * qx + nm.m[2][1] * qy + nm.m[2][2] * qz;
        // normalize(): the zero vector stays zero.
        const FloatH len2 = nx * nx + ny * ny + nz * nz;
        const FloatH inv = FloatH(1.0f) / simd::stdx::sqrt(len2);
        const auto positive = len2 > FloatH(0.0f);
        nx = simd::select(positive, nx * inv, FloatH(0.0f));
        ny = simd::select(positive, ny * inv, FloatH(0.0f));
        nz = simd::select(positive, nz * inv, FloatH(0.0f));
        for (size_t i = 0; i < n; ++i) {
            ov.positions[v + i] = {wx[i], wy[i], wz[i]};
            ov.normals[v + i] = {nx[i], ny[i], nz[i]};
        }
    }
}

// Clip-space positions of every job's vertices, and with `world` their world-space positions
// and unit normals, in one parallel loop over the frame's vertices (chunks may span objects).
void transformVertices(const ThreadPool& pool, const Scene& scene, std::span<const VertexJob> jobs,
                       bool world, std::vector<ObjectVertices>& out) {
    if (jobs.empty()) return;
    pool.parallelFor(int64_t(jobs.back().end), 1 << 12, [&](int64_t begin, int64_t end) {
        auto job = std::upper_bound(jobs.begin(), jobs.end(), size_t(begin),
                                    [](size_t v, const VertexJob& j) { return v < j.end; });
        for (; job != jobs.end() && job->begin < size_t(end); ++job) {
            const Object& o = scene.objects[job->object];
            const Mesh& mesh = scene.meshes[size_t(o.mesh)];
            ObjectVertices& ov = out[job->object];
            const size_t b = std::max(job->begin, size_t(begin)) - job->begin;
            const size_t e = std::min(job->end, size_t(end)) - job->begin;
            raster::transformToClipRange(job->clipFromObject, mesh.positions, b, e, ov.clip);
            if (world)
                worldPositionsAndNormals(o.worldFromObject, job->normalMatrix, mesh, b, e, ov);
        }
    });
}

// Orders transparent draws far to near by the view depth of their world bounds' centre, the
// classic painter's sort per object (triangles inside one object keep mesh order). Ties keep
// scene order, so the result is deterministic.
void sortBackToFront(std::span<const ObjectVertices> vertices, const Camera& camera,
                     std::vector<raster::DrawCall>& draws) {
    const Mat4f viewFromWorld = camera.viewFromWorld();
    auto depth = [&](const raster::DrawCall& d) {
        return -viewFromWorld.point(vertices[d.drawId].worldBounds.center()).z;
    };
    std::stable_sort(draws.begin(), draws.end(), [&](const auto& a, const auto& b) {
        return depth(a) > depth(b);
    });
}

}  // namespace

// Overdraw palette: index = fragments per pixel (0 = none); 8 or more is white.
Vec3f overdrawColor(int count) {
    static constexpr Vec3f kPalette[] = {{0, 0, 0},     {0.1f, 0.2f, 0.9f}, {0.1f, 0.8f, 0.3f},
                                         {0.9f, 0.9f, 0.1f}, {1.0f, 0.5f, 0.0f}, {0.9f, 0.1f, 0.1f},
                                         {0.8f, 0.1f, 0.8f}, {0.6f, 0.6f, 0.6f}};
    if (count < 0) count = 0;
    return count < 8 ? kPalette[count] : Vec3f{1, 1, 1};
}

struct Renderer::Impl {
    ThreadPool pool;
    raster::Rasterizer rasterizer;
    raster::Framebuffer framebuffer;
    std::vector<ObjectVertices> vertices;
    std::vector<raster::DrawCall> draws;             // opaque, in scene order
    std::vector<raster::DrawCall> transparentDraws;  // blended, far to near
    std::vector<shading::MipTexture> textures;        // the scene's, with their mip chains
    std::vector<TextureKey> textureKeys;
    pipelines::Pipelines pipelines;  // one of each, so their buffers live from frame to frame
    shadows::ShadowMaps shadowMaps;        // the shadow technique's data, kept between frames
    shadows::RayTracedShadows rayShadows;
    // Screen-space techniques (`--shadows izb|volume|planar`): the camera pass, its depth
    // target, the frame's technique (kept for the izb-samples view) and the provider.
    shadows::CameraSamples cameraSamples;
    raster::Framebuffer sampleTarget;
    std::unique_ptr<shadows::ScreenTechnique> screenTechnique;
    ShadowTechnique screenTechniqueKind = ShadowTechnique::None;
    shadows::ScreenShadows screenShadows;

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
};

Renderer::Renderer(int threads) : impl_(std::make_unique<Impl>(threads)) {}
Renderer::~Renderer() = default;

int Renderer::threadCount() const { return impl_->pool.threadCount(); }

Frame Renderer::render(const Scene& scene, const RenderSettings& settings) {
    Frame frame;
    render(scene, settings, frame);
    return frame;
}

void Renderer::render(const Scene& scene, const RenderSettings& settings, Frame& frame) {
    settings.validate();
    Impl& r = *impl_;
    Timer frameTimer;
    frame.stats = {};
    FrameStats& stats = frame.stats;
    stats.threads = r.pool.threadCount();
    stats.pixels = size_t(settings.width) * size_t(settings.height);

    int cameraIndex = settings.camera >= 0 ? settings.camera : scene.activeCamera;
    if (cameraIndex < 0 || size_t(cameraIndex) >= scene.cameras.size())
        fail("camera {} does not exist: the scene has {} camera(s)", cameraIndex,
             scene.cameras.size());
    const Camera& camera = scene.cameras[size_t(cameraIndex)];
    const float aspect = float(settings.width) / float(settings.height);
    const Mat4f clipFromWorld = camera.clipFromWorld(aspect);

    // What the illumination model needs this frame.
    // `shaded`: a view of lit colour (the image or one of its terms); `colored`: also albedo.
    // `viaPipeline`: also the pipelines' own views (G-buffer channels, light heat map).
    const bool colored = isColorView(settings.view);
    const bool viaPipeline = colored || isPipelineView(settings.view);
    const bool shaded = viaPipeline && settings.view != DebugView::Albedo;
    pipelines::ShadingContext ctx;
    std::vector<shading::PreparedLight> lights;
    const bool shadowView = isShadowView(settings.view);
    if (shaded || shadowView)
        lights = shading::prepareLights(scene.lights, settings.shadowOptions.areaSamples);
    if (viaPipeline) r.updateTextures(scene);
    ctx.lights = lights;
    ctx.specular = settings.specular;
    ctx.sceneAmbient = scene.ambient;
    ctx.eye = camera.eye;
    ctx.orthographic = camera.projection == Camera::Projection::Orthographic;
    ctx.towardsViewer = normalize(camera.eye - camera.target);
    ctx.fog = scene.fog;
    if (settings.fogDistance) ctx.fog.distance = *settings.fogDistance;
    ctx.vertexFog = settings.vertexFog;
    ctx.viewFromWorld = camera.viewFromWorld();
    ctx.view = settings.view;
    ctx.terms = pipelines::termsOf(settings.view);
    ctx.textures = {&r.textures, settings.textureFilter};

    ctx.frameWidth = settings.width;
    ctx.frameHeight = settings.height;

    // Shadows (src/shadows): the maps or the BVH, before any lighting. The shadow views use the
    // selected technique, shadow maps when none is selected (and always for shadow-map; the
    // irregular z-buffer for izb-samples). The screen-space techniques need the camera's view
    // first: they are built after the vertex stage, below.
    ShadowTechnique shadowTechnique = shaded ? settings.shadows : ShadowTechnique::None;
    if (shadowView)
        shadowTechnique = settings.view == DebugView::ShadowMap ||
                                  settings.shadows == ShadowTechnique::None
                              ? ShadowTechnique::Map
                              : settings.shadows;
    if (settings.view == DebugView::IzbSamples) shadowTechnique = ShadowTechnique::Izb;
    const bool screenShadow = isScreenShadow(shadowTechnique);
    // The shadow-error view compares against the ray-traced mask.
    if (settings.view == DebugView::ShadowError && shadowTechnique != ShadowTechnique::RayTraced)
        r.rayShadows.build(scene, settings.shadowOptions, r.pool);
    if (shadowTechnique != ShadowTechnique::None && !screenShadow) {
        Timer shadowTimer;
        if (shadowTechnique == ShadowTechnique::Map) {
            r.shadowMaps.build(scene, settings.shadowOptions, r.pool, &clipFromWorld);
            ctx.shadows = &r.shadowMaps;
        } else {
            r.rayShadows.build(scene, settings.shadowOptions, r.pool);
            ctx.shadows = &r.rayShadows;
        }
        stats.passes.emplace_back("shadows", shadowTimer.elapsedMs());
    }
    // Vertex stage: clip-space positions, world-space positions and normals, and for Gouraud
    // and flat shading the lit colours of vertices or triangles.
    Timer vertexTimer;
    r.vertices.resize(scene.objects.size());
    r.draws.clear();
    r.transparentDraws.clear();
    // First the objects the view volume keeps, then their vertices in one parallel loop (a
    // scene of many small objects would run serially object by object otherwise).
    const bool worldVertices = shaded || settings.view == DebugView::Normal || shadowView;
    r.pool.parallelFor(int64_t(scene.objects.size()), 1, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) {
            const Object& o = scene.objects[size_t(i)];
            ObjectVertices& ov = r.vertices[size_t(i)];
            ov.objectBounds = scene.meshes[size_t(o.mesh)].bounds();
            ov.worldBounds = transformBounds(o.worldFromObject, ov.objectBounds);
        }
    });
    std::vector<VertexJob> jobs;
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        const Mesh& mesh = scene.meshes[size_t(o.mesh)];
        ObjectVertices& ov = r.vertices[i];
        // View-frustum culling per object: one wholly outside a plane of the view volume draws
        // nothing, so it skips the vertex stage and triangle set-up (the image is the same).
        if (outsideViewVolume(clipFromWorld, ov.worldBounds)) {
            ++stats.objectsCulled;
            stats.trianglesCulled += mesh.triangleCount();
            continue;
        }
        const size_t nv = mesh.positions.size();
        ov.clip.resize(nv);
        if (worldVertices) {
            ov.normals.resize(nv);
            ov.positions.resize(nv);
        }
        jobs.push_back({i, clipFromWorld * o.worldFromObject, normalMatrix(o.worldFromObject),
                        jobs.empty() ? 0 : jobs.back().end, 0});
        jobs.back().end = jobs.back().begin + nv;
    }
    transformVertices(r.pool, scene, jobs, worldVertices, r.vertices);
    for (const VertexJob& job : jobs) {
        const size_t i = job.object;
        const Object& o = scene.objects[i];
        const Mesh& mesh = scene.meshes[size_t(o.mesh)];
        const Material& material = scene.materials[size_t(o.material)];
        ObjectVertices& ov = r.vertices[i];
        const size_t nv = mesh.positions.size();
        const bool split = pipelines::hasMaps(material);  // see lit_program.h
        // OpenGL clamps lit colours to [0, 1] before interpolation (GL 2.1 §2.14.6).
        const auto clampLit = [&](std::vector<Color3f>& colors) {
            if (settings.clampVertexColors)
                for (Color3f& c : colors) c = min(max(c, Color3f(0.0f)), Color3f(1.0f));
        };
        // Double-sided materials are lit on both sides (the back with the normals flipped).
        const int sides = material.doubleSided ? 2 : 1;
        ov.lit[1] = {};
        const auto litSides = [&](size_t count, const auto& fetch) {
            for (int side = 0; side < sides; ++side) {
                const float flip = side == 0 ? 1.0f : -1.0f;
                litPoints(r.pool, count, material, ctx, [&](size_t k, Vec3f& p, Vec3f& n) {
                    fetch(k, p, n);
                    n = n * flip;
                }, split, ov.lit[side].colors, ov.lit[side].specular);
                clampLit(ov.lit[side].colors);
                clampLit(ov.lit[side].specular);
            }
        };
        if (shaded && settings.shading == ShadingMode::Gouraud) {
            litSides(nv, [&](size_t v, Vec3f& p, Vec3f& n) {
                p = ov.positions[v];
                n = ov.normals[v];
            });
            if (ctx.fogged() && ctx.vertexFog) {
                ov.vertexFog.resize(nv);
                for (size_t v = 0; v < nv; ++v) {
                    const Vec3f& p = ov.positions[v];
                    ov.vertexFog[v] = ctx.fogFactor(shading::Vec3T<float>{p.x, p.y, p.z});
                }
            }
        } else if (shaded && settings.shading == ShadingMode::Flat) {
            const uint32_t* idx = mesh.indices.data();
            const bool lastVertex = settings.flatPoint == FlatPoint::LastVertex;
            litSides(mesh.triangleCount(), [&](size_t t, Vec3f& p, Vec3f& n) {
                if (lastVertex) {  // OpenGL's provoking vertex: the third, with its own normal
                    p = ov.positions[idx[3 * t + 2]];
                    n = ov.normals[idx[3 * t + 2]];
                    return;
                }
                const Vec3f a = ov.positions[idx[3 * t]], b = ov.positions[idx[3 * t + 1]],
                            c = ov.positions[idx[3 * t + 2]];
                p = (a + b + c) * (1.0f / 3.0f);
                n = normalize(cross(b - a, c - a));
            });
        }
        const Material& m = material;
        raster::DrawCall draw;
        draw.vertices = &ov.clip;
        draw.indices = mesh.indices;
        draw.cull = m.doubleSided ? raster::CullMode::None : raster::CullMode::Back;
        draw.drawId = uint32_t(i);
        // Colour views blend transparent objects after the opaque ones; the other debug views
        // show every surface as opaque.
        if (viaPipeline && m.transparent())
            r.transparentDraws.push_back(draw);
        else
            r.draws.push_back(draw);
    }
    sortBackToFront(r.vertices, camera, r.transparentDraws);
    stats.passes.emplace_back("vertex", vertexTimer.elapsedMs());

    // Screen-space shadows: the camera samples of the opaque draws, then a mask per light.
    if (screenShadow) {
        Timer shadowTimer;
        r.sampleTarget.resize(settings.width, settings.height);
        // The world positions per draw, lent without a copy and handed back.
        std::vector<std::vector<Vec3f>> world(r.vertices.size());
        for (size_t i = 0; i < world.size(); ++i) world[i].swap(r.vertices[i].positions);
        shadows::renderCameraSamples(r.pool, r.rasterizer, r.draws, world, r.sampleTarget,
                                     r.cameraSamples);
        for (size_t i = 0; i < world.size(); ++i) world[i].swap(r.vertices[i].positions);
        // Kept from frame to frame (shadow volumes cache each mesh's edge adjacency, planar
        // shadows each mesh's plane); the IZB holds only its options.
        if (!r.screenTechnique || r.screenTechniqueKind != shadowTechnique ||
            shadowTechnique == ShadowTechnique::Izb) {
            r.screenTechnique =
                shadows::makeScreenTechnique(shadowTechnique, settings.shadowOptions);
            r.screenTechniqueKind = shadowTechnique;
        }
        const shadows::ScreenFrame sf{scene,         r.pool,          r.rasterizer,
                                      clipFromWorld, r.cameraSamples, r.sampleTarget};
        r.screenShadows.build(sf, *r.screenTechnique, settings.shadowOptions);
        ctx.shadows = &r.screenShadows;
        stats.passes.emplace_back("shadows", shadowTimer.elapsedMs());
    }
    // The light the shadow views show: ShadowOptions::debugLight or the first shadowed one.
    int shadowLight = -1;
    if (ctx.shadows) {
        const int wanted = settings.shadowOptions.debugLight;
        for (int i = 0; i < int(scene.lights.size()) && shadowLight < 0; ++i)
            if (ctx.shadows->casts(i) && (wanted < 0 || wanted == i)) shadowLight = i;
    }

    Timer clearTimer;
    r.framebuffer.resize(settings.width, settings.height);
    raster::Framebuffer& fb = r.framebuffer;
    const Color3f bg = settings.view == DebugView::Shaded ? scene.background : Color3f{0};
    fb.clear(r.pool, {bg.x, bg.y, bg.z, 1.0f});
    stats.passes.emplace_back("clear", clearTimer.elapsedMs());

    SceneView view{&scene, &r.vertices};
    if (viaPipeline) {
        // The lit views: the selected pipeline decides which points and lights get shaded.
        pipelines::PassLog log;
        pipelines::FrameContext fc{scene,        settings,  camera,   clipFromWorld,
                                   ctx.viewFromWorld, camera.clipFromView(aspect), ctx,
                                   view,         r.draws,   r.transparentDraws,
                                   r.pool,       r.rasterizer, fb,    log};
        r.pipelines.render(settings.pipeline, fc);
        for (const auto& p : log.passes) stats.passes.push_back(p);
        stats.memory = log.memory;
        stats.trianglesIn = log.trianglesIn;
        stats.trianglesRasterized = log.trianglesRasterized;
        stats.fragments = log.fragments;
        stats.lightListCell = log.lightLists.cell;
        stats.lightListCells = log.lightLists.cells;
        stats.lightsPerCellMean = log.lightLists.mean;
        stats.lightsPerCellMax = log.lightLists.max;
    } else {
        // Geometric debug views: one pass of the whole scene, the same in every pipeline.
        raster::PassState state;
        raster::RasterStats rs;
        auto pass = [&](const auto& program) {
            rs = r.rasterizer.draw(r.pool, r.draws, state, program, fb);
        };
        switch (settings.view) {
            case DebugView::Normal: pass(NormalProgram{view}); break;
            case DebugView::PrimitiveId: pass(PrimitiveIdProgram{}); break;
            case DebugView::Depth: pass(raster::DepthOnlyProgram{}); break;
            case DebugView::ShadowMask:
            case DebugView::Penumbra:
            case DebugView::ShadowError: {
                auto first = std::find_if(lights.begin(), lights.end(), [&](const auto& l) {
                    return l.source == shadowLight;
                });
                auto last = std::find_if(first, lights.end(), [&](const auto& l) {
                    return l.source != shadowLight;
                });
                const shadows::ShadowProvider* reference = nullptr;
                if (settings.view == DebugView::ShadowError)
                    reference = &r.rayShadows;
                pass(ShadowMaskProgram{view, ctx.shadows,
                                       std::span<const shading::PreparedLight>(first, last),
                                       settings.width, settings.height, reference,
                                       settings.view == DebugView::Penumbra});
                break;
            }
            case DebugView::ShadowMap: break;   // resolved from the map below
            case DebugView::IzbSamples: break;  // resolved from the grid below
            case DebugView::Overdraw:
                state.depthFunc = raster::CompareFunc::Always;
                state.depthWrite = false;
                state.blend = raster::BlendMode::Additive;
                pass(CountProgram{});
                break;
            default: break;  // colour views: above
        }
        stats.passes.emplace_back("geometry", rs.setupMs);
        stats.passes.emplace_back("raster", rs.rasterMs);
        stats.trianglesIn = rs.trianglesIn;
        stats.trianglesRasterized = rs.trianglesSetUp;
        stats.fragments = rs.fragments;
    }
    stats.memory.emplace_back("framebuffer", fb.memoryBytes());
    if (ctx.shadows == &r.shadowMaps)
        stats.memory.emplace_back("shadow maps", r.shadowMaps.memoryBytes());
    else if (ctx.shadows == &r.rayShadows)
        stats.memory.emplace_back("shadow bvh", r.rayShadows.memoryBytes());
    else if (ctx.shadows == &r.screenShadows) {
        stats.memory.emplace_back("camera samples", r.cameraSamples.memoryBytes());
        stats.memory.emplace_back("shadow masks", r.screenShadows.memoryBytes());
        if (const auto* izb = dynamic_cast<const shadows::IrregularZBuffer*>(r.screenTechnique.get()))
            stats.memory.emplace_back("izb grid", izb->memoryBytes());
        stats.shadowFallbackLanes = size_t(r.screenShadows.fallbackLanes());
    }

    // Resolve: debug views become display values, stored unencoded (Encoding::Linear).
    Timer resolveTimer;
    frame.encoding = colored ? settings.encoding : Encoding::Linear;
    Image& img = frame.image;
    const int width = settings.width;
    if (frame.wantRgba8) frame.rgba8.resize(size_t(width) * size_t(settings.height) * 4);
    const auto encodeRow = [&](int y, int x0, int count) {
        encode8(&img.at(x0, y), size_t(count), frame.encoding,
                frame.rgba8.data() + (size_t(y) * size_t(width) + size_t(x0)) * 4);
    };
    std::atomic<size_t> nonFinite{0};
    if (colored) {
        // Exposure and tone curve (linear RGB, before the output encoding) and the image's
        // contract, on each tile's planes as it is resolved; the viewer's 8-bit rows are encoded
        // right after, while they are in cache.
        const float exposure = shading::exposureScale(settings.exposure);
        const auto toneMapped = [&](const float* const src[4], float* const dst[4], int count) {
            if (const size_t bad =
                    shading::toneMapPlanes(settings.toneMap, src, dst, count, exposure))
                nonFinite += bad;
        };
        fb.resolveColor(r.pool, img, toneMapped,
                        frame.wantRgba8 ? std::function<void(int, int, int)>(encodeRow) : nullptr);
        stats.nonFiniteValues = nonFinite;
        stats.passes.emplace_back("resolve", resolveTimer.elapsedMs());
        stats.frameMs = frameTimer.elapsedMs();
        return;
    }
    fb.resolveColor(r.pool, frame.image);
    // Depth view: linear eye depth, normalised over the covered pixels (nearest white,
    // farthest dark); the range needs one pass over the depths first.
    std::vector<float> depth;
    float lo = INFINITY, hi = -INFINITY;
    if (settings.view == DebugView::Depth) {
        depth = fb.resolveDepth(r.pool);
        const bool ortho = camera.projection == Camera::Projection::Orthographic;
        const float n = camera.zNear, f = camera.zFar;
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
    }
    // Shadow-map view: the light's first view, its finite depths normalised like the depth view.
    const shadows::LightView* mapView = nullptr;
    if (settings.view == DebugView::ShadowMap && ctx.shadows == &r.shadowMaps) {
        const shadows::ShadowMap* m = r.shadowMaps.mapOf(shadowLight);
        if (m && !m->views.empty()) mapView = &m->views[0];
        if (mapView)
            for (float d : mapView->depth)
                if (d < INFINITY) lo = std::min(lo, d), hi = std::max(hi, d);
    }
    // izb-samples view: the light's grid, its counts resampled to the image.
    const shadows::IrregularZBuffer::CellCounts* cells = nullptr;
    if (settings.view == DebugView::IzbSamples)
        if (const auto* izb = dynamic_cast<const shadows::IrregularZBuffer*>(r.screenTechnique.get()))
            cells = izb->cellCounts(shadowLight);
    const float span = hi > lo ? hi - lo : 1.0f;
    // One pass maps every pixel to its view's output and enforces the contract: never NaN or
    // infinity in the image, whatever the scene holds.
    r.pool.parallelFor(img.height(), 16, [&](int64_t rowBegin, int64_t rowEnd) {
        size_t bad = 0;
        for (int64_t y = rowBegin; y < rowEnd; ++y) {
            for (int x = 0; x < img.width(); ++x) {
                Vec4f& p = img.at(x, int(y));
                if (settings.view == DebugView::Depth) {
                    const float d = depth[size_t(y) * size_t(img.width()) + size_t(x)];
                    const float v = d >= 0 ? 1.0f - 0.85f * (d - lo) / span : 0.0f;
                    p = {v, v, v, 1.0f};
                } else if (settings.view == DebugView::ShadowMap) {
                    float v = 0.0f;
                    if (mapView) {
                        const int s = mapView->size;
                        const int mx = std::min(s - 1, int(int64_t(x) * s / img.width()));
                        const int my = std::min(s - 1, int(y * s / img.height()));
                        const float d = mapView->depth[size_t(my) * size_t(s) + size_t(mx)];
                        v = d < INFINITY ? 1.0f - 0.85f * (d - lo) / span : 0.0f;
                    }
                    p = {v, v, v, 1.0f};
                } else if (settings.view == DebugView::IzbSamples) {
                    Vec3f c{0, 0, 0};
                    if (cells && cells->width > 0) {
                        const int cx = std::min(cells->width - 1,
                                                int(int64_t(x) * cells->width / img.width()));
                        const int cy = std::min(cells->height - 1,
                                                int(y * cells->height / img.height()));
                        const uint32_t n =
                            cells->counts[size_t(cy) * size_t(cells->width) + size_t(cx)];
                        c = izbHeat(n);
                    }
                    p = {c.x, c.y, c.z, 1.0f};
                } else if (settings.view == DebugView::Overdraw) {
                    const Vec3f c = overdrawColor(int(std::lround(p.x)));
                    p = {c.x, c.y, c.z, 1.0f};
                }
                for (int c = 0; c < 4; ++c)
                    if (!std::isfinite(p[c])) p[c] = 0.0f, ++bad;
            }
            if (frame.wantRgba8) encodeRow(int(y), 0, img.width());
        }
        nonFinite += bad;
    });
    stats.nonFiniteValues = nonFinite;
    stats.passes.emplace_back("resolve", resolveTimer.elapsedMs());
    stats.frameMs = frameTimer.elapsedMs();
}

}  // namespace lucerna
