#include "render/renderer.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/error.h"
#include "core/parallel.h"
#include "core/timer.h"
#include "raster/rasterizer.h"

namespace lucerna {

using raster::ColorL;
using raster::Fragments;
using simd::FloatL;

namespace {

// World-space per-vertex data of one object, the vertex stage's output.
struct ObjectVertices {
    raster::ClipVertices clip;
    std::vector<Vec3f> normals;  // world space, unit length
};

struct Vec3L {
    FloatL x, y, z;
};

inline Vec3L interpolate(const Fragments& f, Vec3f a, Vec3f b, Vec3f c) {
    return {f.b0 * a.x + f.b1 * b.x + f.b2 * c.x, f.b0 * a.y + f.b1 * b.y + f.b2 * c.y,
            f.b0 * a.z + f.b1 * b.z + f.b2 * c.z};
}

inline Vec3L normalizeL(const Vec3L& v) {
    FloatL len2 = v.x * v.x + v.y * v.y + v.z * v.z;
    FloatL inv = simd::select(len2 > 0.0f, 1.0f / simd::sqrt(len2), FloatL(0.0f));
    return {v.x * inv, v.y * inv, v.z * inv};
}

// What every fragment program of the renderer reads: the scene and the vertex stage output.
struct SceneView {
    const Scene* scene;
    const std::vector<ObjectVertices>* vertices;

    // The interpolated, renormalised world normal, flipped to face the viewer on back faces.
    [[gnu::always_inline]] Vec3L normal(const Fragments& f) const {
        const Object& o = scene->objects[f.triangle->drawId];
        const uint32_t* idx = scene->meshes[size_t(o.mesh)].indices.data() +
                              3 * size_t(f.triangle->primitiveId);
        const std::vector<Vec3f>& n = (*vertices)[f.triangle->drawId].normals;
        Vec3L v = normalizeL(interpolate(f, n[idx[0]], n[idx[1]], n[idx[2]]));
        if (!f.frontFacing) v = {-v.x, -v.y, -v.z};
        return v;
    }
};

// Until the illumination model lands: Lambert under a white headlight shining along the view
// direction, plus the scene's ambient light and the material's emission.
struct HeadlightProgram {
    static constexpr bool kShades = true;
    SceneView view;
    Vec3f toLight;  // unit vector towards the headlight (opposite the view direction)
    void shade(const Fragments& f, ColorL& out) const {
        const Material& m =
            view.scene->materials[size_t(view.scene->objects[f.triangle->drawId].material)];
        Vec3L n = view.normal(f);
        FloatL lambert = simd::max(n.x * toLight.x + n.y * toLight.y + n.z * toLight.z, FloatL(0.0f));
        Color3f amb = view.scene->ambient * m.ambient;
        out.r = m.emission.x + amb.x + m.diffuse.x * lambert;
        out.g = m.emission.y + amb.y + m.diffuse.y * lambert;
        out.b = m.emission.z + amb.z + m.diffuse.z * lambert;
        out.a = FloatL(m.opacity);
    }
};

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

// Orders transparent draws far to near by the view depth of their world bounds' centre, the
// classic painter's sort per object (triangles inside one object keep mesh order). Ties keep
// scene order, so the result is deterministic.
void sortBackToFront(const Scene& scene, const Camera& camera,
                     std::vector<raster::DrawCall>& draws) {
    const Mat4f viewFromWorld = camera.viewFromWorld();
    auto depth = [&](const raster::DrawCall& d) {
        const Object& o = scene.objects[d.drawId];
        Bounds3f b = transformBounds(o.worldFromObject, scene.meshes[size_t(o.mesh)].bounds());
        return -viewFromWorld.point(b.center()).z;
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
    explicit Impl(int threads) : pool(threads) {}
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

    // Vertex stage: clip-space positions and world-space normals of every object.
    Timer vertexTimer;
    r.vertices.resize(scene.objects.size());
    r.draws.clear();
    r.transparentDraws.clear();
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        const Mesh& mesh = scene.meshes[size_t(o.mesh)];
        ObjectVertices& ov = r.vertices[i];
        raster::transformToClip(r.pool, clipFromWorld * o.worldFromObject, mesh.positions,
                                ov.clip);
        if (settings.view == DebugView::Shaded || settings.view == DebugView::Normal) {
            const Mat4f nm = normalMatrix(o.worldFromObject);
            ov.normals.resize(mesh.positions.size());
            const bool hasNormals = mesh.normals.size() == mesh.positions.size();
            r.pool.parallelFor(int64_t(mesh.positions.size()), 1 << 14, [&](int64_t b, int64_t e) {
                for (int64_t v = b; v < e; ++v)
                    ov.normals[size_t(v)] =
                        normalize(nm.vector(hasNormals ? mesh.normals[size_t(v)] : Vec3f{0, 0, 1}));
            });
        }
        const Material& m = scene.materials[size_t(o.material)];
        raster::DrawCall draw;
        draw.vertices = &ov.clip;
        draw.indices = mesh.indices;
        draw.cull = m.doubleSided ? raster::CullMode::None : raster::CullMode::Back;
        draw.drawId = uint32_t(i);
        // The shaded view blends transparent objects after the opaque ones; debug views show
        // every surface as opaque.
        if (settings.view == DebugView::Shaded && m.transparent())
            r.transparentDraws.push_back(draw);
        else
            r.draws.push_back(draw);
    }
    sortBackToFront(scene, camera, r.transparentDraws);
    stats.passes.emplace_back("vertex", vertexTimer.elapsedMs());

    Timer clearTimer;
    r.framebuffer.resize(settings.width, settings.height);
    raster::Framebuffer& fb = r.framebuffer;
    const Color3f bg = settings.view == DebugView::Shaded ? scene.background : Color3f{0};
    fb.clear(r.pool, {bg.x, bg.y, bg.z, 1.0f});
    stats.passes.emplace_back("clear", clearTimer.elapsedMs());

    raster::PassState state;
    raster::RasterStats rs;
    auto pass = [&](const std::vector<raster::DrawCall>& draws, const raster::PassState& st,
                    const auto& program) {
        raster::RasterStats p = r.rasterizer.draw(r.pool, draws, st, program, fb);
        rs.setupMs += p.setupMs;
        rs.rasterMs += p.rasterMs;
        rs.trianglesIn += p.trianglesIn;
        rs.trianglesSetUp += p.trianglesSetUp;
        rs.fragments += p.fragments;
    };
    SceneView view{&scene, &r.vertices};
    switch (settings.view) {
        case DebugView::Shaded: {
            const HeadlightProgram program{view, normalize(camera.eye - camera.target)};
            pass(r.draws, state, program);
            if (!r.transparentDraws.empty()) {
                // Transparent surfaces: sorted far to near, blended over what is behind them,
                // depth-tested against the opaque scene but not written.
                raster::PassState blended;
                blended.depthWrite = false;
                blended.blend = raster::BlendMode::Alpha;
                pass(r.transparentDraws, blended, program);
            }
            break;
        }
        case DebugView::Normal:
            pass(r.draws, state, NormalProgram{view});
            break;
        case DebugView::PrimitiveId:
            pass(r.draws, state, PrimitiveIdProgram{});
            break;
        case DebugView::Depth:
            pass(r.draws, state, raster::DepthOnlyProgram{});
            break;
        case DebugView::Overdraw:
            state.depthFunc = raster::CompareFunc::Always;
            state.depthWrite = false;
            state.blend = raster::BlendMode::Additive;
            pass(r.draws, state, CountProgram{});
            break;
    }
    stats.passes.emplace_back("geometry", rs.setupMs);
    stats.passes.emplace_back("raster", rs.rasterMs);
    stats.trianglesIn = rs.trianglesIn;
    stats.trianglesRasterized = rs.trianglesSetUp;
    stats.fragments = rs.fragments;

    // Resolve: debug views become display values, stored unencoded (Encoding::Linear).
    Timer resolveTimer;
    fb.resolveColor(r.pool, frame.image);
    frame.encoding = settings.view == DebugView::Shaded ? settings.encoding : Encoding::Linear;
    Image& img = frame.image;
    auto forEachRow = [&](const std::function<void(int y)>& fn) {
        r.pool.parallelFor(img.height(), 16, [&](int64_t b, int64_t e) {
            for (int64_t y = b; y < e; ++y) fn(int(y));
        });
    };
    if (settings.view == DebugView::Depth) {
        // Linear eye depth, normalised over the covered pixels: nearest white, farthest dark.
        std::vector<float> depth = fb.resolveDepth(r.pool);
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
        }
        float lo = INFINITY, hi = -INFINITY;
        for (float d : depth)
            if (d >= 0) lo = std::min(lo, d), hi = std::max(hi, d);
        const float span = hi > lo ? hi - lo : 1.0f;
        forEachRow([&](int y) {
            for (int x = 0; x < img.width(); ++x) {
                float d = depth[size_t(y) * size_t(img.width()) + size_t(x)];
                float v = d >= 0 ? 1.0f - 0.85f * (d - lo) / span : 0.0f;
                img.at(x, y) = {v, v, v, 1.0f};
            }
        });
    } else if (settings.view == DebugView::Overdraw) {
        forEachRow([&](int y) {
            for (int x = 0; x < img.width(); ++x) {
                Vec3f c = overdrawColor(int(std::lround(img.at(x, y).x)));
                img.at(x, y) = {c.x, c.y, c.z, 1.0f};
            }
        });
    }
    // The contract: never an image with NaN or infinity, whatever the scene holds.
    forEachRow([&](int y) {
        for (int x = 0; x < img.width(); ++x)
            for (int c = 0; c < 4; ++c)
                if (!std::isfinite(img.at(x, y)[c])) img.at(x, y)[c] = 0.0f;
    });
    stats.passes.emplace_back("resolve", resolveTimer.elapsedMs());
    stats.frameMs = frameTimer.elapsedMs();
}

}  // namespace lucerna
