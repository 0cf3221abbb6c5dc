// Shadow maps: the depth passes and the lookups (the technique is documented in shadow_map.h).
#include "shadows/shadow_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/timer.h"
#include "raster/block.h"

namespace lucerna::shadows {

using shading::Vec3T;

namespace {

constexpr float kEmpty = std::numeric_limits<float>::infinity();
constexpr float kMaxTan = 10.0f;  // slope bias: tanθ clamped (θ ≈ 84°)
constexpr int kSearchTaps = 6;    // PCSS blocker search: 6×6 taps
constexpr int kFilterTaps = 8;    // PCSS filter: 8×8 taps
constexpr float kMaxSearchTexels = 32.0f;
constexpr float kMaxFilterTexels = 48.0f;

Vec3f anyUp(Vec3f dir) {
    return std::abs(dir.y) < 0.99f ? Vec3f{0, 1, 0} : Vec3f{1, 0, 0};
}

// Distances from `eye` to the bounds: the nearest point (0 inside) and the farthest corner.
std::pair<float, float> depthRange(const Bounds3f& b, Vec3f eye) {
    float near2 = 0.0f, far = 0.0f;
    for (int i = 0; i < 3; ++i) {
        const float v = eye[i] < b.lo[i]   ? b.lo[i] - eye[i]
                        : eye[i] > b.hi[i] ? eye[i] - b.hi[i]
                                           : 0.0f;
        near2 += v * v;
    }
    for (int c = 0; c < 8; ++c) far = std::max(far, length(b.corner(c) - eye));
    far = std::max(far * 1.01f, 1e-3f);
    const float zNear = std::max(std::sqrt(near2) * 0.95f, far * 1e-3f);
    return {zNear, far};
}

LightView perspectiveView(Vec3f eye, Vec3f dir, Vec3f up, float fovDeg, const Bounds3f& b,
                          int size) {
    LightView v;
    v.perspective = true;
    v.size = size;
    std::tie(v.zNear, v.zFar) = depthRange(b, eye);
    v.viewFromWorld = lookAt(eye, eye + dir, up);
    v.clipFromWorld = perspective(fovDeg, 1.0f, v.zNear, v.zFar) * v.viewFromWorld;
    v.texelScale = 2.0f * std::tan(fovDeg * 0.5f * float(M_PI) / 180.0f) / float(size);
    return v;
}

// Sutherland–Hodgman: the part of convex polygon `poly` where plane·(p, 1) ≥ 0.
std::vector<Vec3f> clipPolygon(const std::vector<Vec3f>& poly, Vec4f plane) {
    std::vector<Vec3f> out;
    const auto side = [&](Vec3f p) {
        return double(plane.x) * p.x + double(plane.y) * p.y + double(plane.z) * p.z + plane.w;
    };
    for (size_t i = 0; i < poly.size(); ++i) {
        const Vec3f a = poly[i], b = poly[(i + 1) % poly.size()];
        const double da = side(a), db = side(b);
        if (da >= 0) out.push_back(a);
        if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * float(da / (da - db)));
    }
    return out;
}

// The vertices of the intersection of two convex polyhedra, each given by its six faces (as
// polygons) and its six inward planes: every face of one clipped by the planes of the other.
std::vector<Vec3f> intersectionVertices(const std::vector<Vec3f> (&facesA)[6],
                                        const Vec4f (&planesA)[6],
                                        const std::vector<Vec3f> (&facesB)[6],
                                        const Vec4f (&planesB)[6]) {
    std::vector<Vec3f> out;
    const auto clipAll = [&](const std::vector<Vec3f>(&faces)[6], const Vec4f(&planes)[6]) {
        for (const std::vector<Vec3f>& face : faces) {
            std::vector<Vec3f> poly = face;
            for (const Vec4f& plane : planes) poly = clipPolygon(poly, plane);
            out.insert(out.end(), poly.begin(), poly.end());
        }
    };
    clipAll(facesA, planesB);
    clipAll(facesB, planesA);
    return out;
}

// The six faces (corner polygons) of the hexahedron with corners c[i], bit k of i choosing the
// far side along axis k.
void hexahedronFaces(const Vec3f (&c)[8], std::vector<Vec3f> (&faces)[6]) {
    for (int axis = 0; axis < 3; ++axis)
        for (int s = 0; s < 2; ++s) {
            const int u = 1 << ((axis + 1) % 3), v = 1 << ((axis + 2) % 3), base = s << axis;
            faces[axis * 2 + s] = {c[base], c[base | u], c[base | u | v], c[base | v]};
        }
}

// The light-space bounds (across the light) of the part of `scene` the camera sees; false when
// it sees none of it.
bool visibleBoundsAcross(const Bounds3f& scene, const Mat4f& clipFromWorld,
                         const Mat4f& lightFromWorld, float& x0, float& x1, float& y0, float& y1) {
    bool ok = false;
    const Mat4f worldFromClip = inverse(clipFromWorld, &ok);
    if (!ok) return false;
    Vec3f box[8], frustum[8];
    for (int i = 0; i < 8; ++i) {
        box[i] = scene.corner(i);
        const Vec4f p = worldFromClip * Vec4f(i & 1 ? 1.0f : -1.0f, i & 2 ? 1.0f : -1.0f,
                                              i & 4 ? 1.0f : -1.0f, 1.0f);
        if (!(std::abs(p.w) > 0)) return false;
        frustum[i] = p.xyz() / p.w;
    }
    std::vector<Vec3f> boxFaces[6], frustumFaces[6];
    hexahedronFaces(box, boxFaces);
    hexahedronFaces(frustum, frustumFaces);
    // Inward planes: the box's from its bounds, the view volume's from the clip matrix's rows
    // (w ± x, w ± y, w ± z ≥ 0; Gribb and Hartmann).
    const Vec4f boxPlanes[6] = {{1, 0, 0, -scene.lo.x}, {-1, 0, 0, scene.hi.x},
                                {0, 1, 0, -scene.lo.y}, {0, -1, 0, scene.hi.y},
                                {0, 0, 1, -scene.lo.z}, {0, 0, -1, scene.hi.z}};
    const Mat4f& m = clipFromWorld;
    const auto row = [&](int r) { return Vec4f{m(r, 0), m(r, 1), m(r, 2), m(r, 3)}; };
    const Vec4f viewPlanes[6] = {row(3) + row(0), row(3) - row(0), row(3) + row(1),
                                 row(3) - row(1), row(3) + row(2), row(3) - row(2)};
    const std::vector<Vec3f> points =
        intersectionVertices(boxFaces, boxPlanes, frustumFaces, viewPlanes);
    if (points.empty()) return false;
    x0 = y0 = std::numeric_limits<float>::infinity();
    x1 = y1 = -std::numeric_limits<float>::infinity();
    for (Vec3f p : points) {
        const Vec3f q = lightFromWorld.point(p);
        x0 = std::min(x0, q.x), x1 = std::max(x1, q.x);
        y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
    }
    return std::isfinite(x0) && std::isfinite(x1) && std::isfinite(y0) && std::isfinite(y1);
}

void addCube(ShadowMap& m, const Bounds3f& b, int size) {
    m.kind = ShadowMap::Kind::Cube;
    const Vec3f axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    const Vec3f ups[6] = {{0, 1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}, {0, 1, 0}, {0, 1, 0}};
    for (int f = 0; f < 6; ++f)
        m.views.push_back(perspectiveView(m.position, axes[f], ups[f], 90.0f, b, size));
}

// Elements of lanes: data[index] per lane.
inline float gather(const float* data, int32_t i) {
    return data[i];
}
inline FloatL gather(const float* data, const simd::IntL& i) {
    return FloatL([&](auto l) { return data[i[l]]; });
}

template <class F>
inline F absF(const F& x) {
    return simd::max(x, F(0.0f) - x);
}

// A receiver projected into one view.
template <class F>
struct Receiver {
    F x, y;   // continuous texel coordinates (texel (i, j) spans [i, i+1) × [j, j+1))
    F depth;  // linear depth from the light, after the normal offset
    F texel;  // world size of a texel at that depth
    simd::Mask<F> inside;
};

template <class F>
Receiver<F> project(const LightView& v, const ShadowOptions& o, const Vec3T<F>& p,
                    const Vec3T<F>& n, bool clampToView) {
    const Mat4f& V = v.viewFromWorld;
    const auto depthOf = [&](const Vec3T<F>& q) {
        return F(0.0f) - (q.x * V(2, 0) + q.y * V(2, 1) + q.z * V(2, 2) + V(2, 3));
    };
    Receiver<F> r;
    const F d0 = depthOf(p);
    const F tw = v.perspective ? F(v.texelScale) * simd::max(d0, F(v.zNear)) : F(v.texelScale);
    const Vec3T<F> q = p + n * (tw * F(o.normalBias));
    const Mat4f& M = v.clipFromWorld;
    const F cx = q.x * M(0, 0) + q.y * M(0, 1) + q.z * M(0, 2) + M(0, 3);
    const F cy = q.x * M(1, 0) + q.y * M(1, 1) + q.z * M(1, 2) + M(1, 3);
    F nx = cx, ny = cy;
    r.depth = depthOf(q);
    if (v.perspective) {
        const F w = simd::max(r.depth, F(v.zNear * 1e-3f));
        const F inv = F(1.0f) / w;
        nx = cx * inv;
        ny = cy * inv;
    }
    const float half = 0.5f * float(v.size);
    r.x = (nx + F(1.0f)) * F(half);
    r.y = (F(1.0f) - ny) * F(half);
    r.texel = tw;
    const F hi(float(v.size));
    r.inside = r.x >= F(0.0f) && r.x < hi && r.y >= F(0.0f) && r.y < hi && r.depth > F(0.0f);
    if (v.perspective) r.inside = r.inside && r.depth < F(v.zFar);
    if (clampToView) {
        r.x = simd::min(simd::max(r.x, F(0.0f)), hi - F(0.5f));
        r.y = simd::min(simd::max(r.y, F(0.0f)), hi - F(0.5f));
        r.inside = r.depth > F(0.0f);
    }
    return r;
}

// The map's depth at texel (floor(x) + dx, floor(y) + dy), clamped to the map.
template <class F>
inline F tap(const LightView& v, const F& x, const F& y) {
    const F hi(float(v.size) - 0.5f);
    const F cx = simd::min(simd::max(x, F(0.0f)), hi);
    const F cy = simd::min(simd::max(y, F(0.0f)), hi);
    const auto ix = simd::toInt(cx), iy = simd::toInt(cy);
    return gather(v.depth.data(), iy * v.size + ix);
}

// Fraction of the K×K taps around (x, y), spaced `step` texels, whose depth is not in front of
// `depth`.
template <class F>
F pcf(const LightView& v, const Receiver<F>& r, const F& depth, int taps, const F& step) {
    F lit(0.0f);
    const float c = 0.5f * float(taps - 1);
    for (int j = 0; j < taps; ++j)
        for (int i = 0; i < taps; ++i) {
            const F d = tap(v, r.x + step * F(float(i) - c), r.y + step * F(float(j) - c));
            lit = lit + simd::select(depth <= d, F(1.0f), F(0.0f));
        }
    return lit * F(1.0f / float(taps * taps));
}

// Visibility of the lanes of one view: hard, PCF or PCSS.
template <class F>
F viewVisibility(const ShadowMap& m, const LightView& v, const ShadowOptions& o, const Vec3T<F>& p,
                 const Vec3T<F>& n, const F& tanTheta, const simd::Mask<F>& active) {
    const Receiver<F> r = project(v, o, p, n, m.kind == ShadowMap::Kind::Cube);
    const simd::Mask<F> use = active && r.inside;
    if (!simd::any(use)) return F(1.0f);
    const F slope = F(o.slopeBias) * tanTheta;
    F vis;
    if (m.lightSize > 0.0f && o.softShadows == SoftShadows::Pcss && v.perspective) {
        // PCSS (Fernando 2005). 1. Blocker search over the part of the map that can hide the
        // light (blockers down to a third of the receiver's depth): radius w/(d_r·s) texels.
        const F perDepth(v.texelScale);
        const F radius = simd::min(simd::max(F(m.lightSize) / (r.depth * perDepth), F(1.0f)),
                                   F(kMaxSearchTexels));
        const F searchDepth = r.depth - r.texel * (F(o.constantBias) + slope * (F(1.0f) + radius));
        F sum(0.0f), count(0.0f);
        const F step = radius * F(2.0f / float(kSearchTaps - 1));
        const float c = 0.5f * float(kSearchTaps - 1);
        for (int j = 0; j < kSearchTaps; ++j)
            for (int i = 0; i < kSearchTaps; ++i) {
                const F d = tap(v, r.x + step * F(float(i) - c), r.y + step * F(float(j) - c));
                const auto blocker = d < searchDepth;
                sum = sum + simd::select(blocker, d, F(0.0f));
                count = count + simd::select(blocker, F(1.0f), F(0.0f));
            }
        const auto none = count == F(0.0f);
        const F blocker = sum / simd::max(count, F(1.0f));
        // 2. Penumbra width at the receiver, w_p = w·(d_r − d_b)/d_b, and 3. PCF over it.
        const F wp =
            F(m.lightSize) * simd::max(r.depth - blocker, F(0.0f)) / simd::max(blocker, F(v.zNear));
        const F filter = simd::min(simd::max(F(0.5f) * wp / r.texel, F(0.5f)), F(kMaxFilterTexels));
        const F depth = r.depth - r.texel * (F(o.constantBias) + slope * (F(1.0f) + filter));
        vis = pcf(v, r, depth, kFilterTaps, filter * F(2.0f / float(kFilterTaps - 1)));
        vis = simd::select(none, F(1.0f), vis);
    } else {
        const int radius = (o.pcf - 1) / 2;
        const F depth = r.depth - r.texel * (F(o.constantBias) + slope * F(1.0f + float(radius)));
        vis = pcf(v, r, depth, o.pcf, F(1.0f));
    }
    return simd::select(use, vis, F(1.0f));
}

}  // namespace

size_t ShadowMap::memoryBytes() const {
    size_t b = 0;
    for (const LightView& v : views) b += v.depth.size() * sizeof(float);
    return b;
}

template <class F>
F shadowMapVisibility(const ShadowMap& m, const ShadowOptions& o, const Vec3T<F>& p,
                      const Vec3T<F>& ng, const simd::Mask<F>& active) {
    if (m.views.empty()) return F(1.0f);
    // Non-surfaces: non-finite positions or zero normals.
    const F n2 = dot(ng, ng);
    simd::Mask<F> live = active && n2 > F(0.0f) && n2 < F(std::numeric_limits<float>::max()) &&
                         p.x * F(0.0f) == F(0.0f) && p.y * F(0.0f) == F(0.0f) &&
                         p.z * F(0.0f) == F(0.0f);
    if (!simd::any(live)) return F(1.0f);
    // The unit normal turned towards the light, and tanθ.
    Vec3T<F> toLight;
    if (m.kind == ShadowMap::Kind::Orthographic) {
        toLight = shading::broadcast<F>(m.towardsLight);
    } else {
        toLight = shading::broadcast<F>(m.position) - p;
        const F len2 = simd::max(dot(toLight, toLight), F(1e-30f));
        toLight = toLight * simd::rsqrt(len2);
    }
    Vec3T<F> n = ng * simd::rsqrt(simd::max(n2, F(1e-30f)));
    F cosT = dot(n, toLight);
    const F sign = simd::select(cosT < F(0.0f), F(-1.0f), F(1.0f));
    n = n * sign;
    cosT = simd::max(cosT * sign, F(1e-3f));
    const F sinT = simd::sqrt(simd::max(F(1.0f) - cosT * cosT, F(0.0f)));
    const F tanT = simd::min(sinT / cosT, F(kMaxTan));
    if (m.kind != ShadowMap::Kind::Cube) return viewVisibility(m, m.views[0], o, p, n, tanT, live);

    // Cube: each lane reads the face of its major axis.
    const Vec3T<F> d = p - shading::broadcast<F>(m.position);
    const F ax = absF(d.x), ay = absF(d.y), az = absF(d.z);
    const auto isX = ax >= ay && ax >= az;
    const auto isY = !isX && ay >= az;
    const auto isZ = !isX && !isY;
    const simd::Mask<F> faces[6] = {isX && d.x >= F(0.0f), isX && d.x < F(0.0f),
                                    isY && d.y >= F(0.0f), isY && d.y < F(0.0f),
                                    isZ && d.z >= F(0.0f), isZ && d.z < F(0.0f)};
    F vis(1.0f);
    for (int f = 0; f < 6; ++f) {
        const simd::Mask<F> on = live && faces[f];
        if (!simd::any(on)) continue;
        vis = simd::select(on, viewVisibility(m, m.views[size_t(f)], o, p, n, tanT, on), vis);
    }
    return vis;
}

template float shadowMapVisibility(const ShadowMap&, const ShadowOptions&, const Vec3T<float>&,
                                   const Vec3T<float>&, const bool&);
template FloatL shadowMapVisibility(const ShadowMap&, const ShadowOptions&, const Vec3T<FloatL>&,
                                    const Vec3T<FloatL>&, const MaskL&);

void ShadowMaps::renderView(const Scene& scene, LightView& view, const ThreadPool& pool) {
    const int size = view.size;
    scratch_.resize(size, size);
    // Depth only: clear the depth planes (colour is never written).
    pool.parallelFor(scratch_.tileCount(), 4, [&](int64_t b, int64_t e) {
        for (int64_t t = b; t < e; ++t)
            std::fill_n(scratch_.depth(int(t)), raster::kPixelsPerTile, 1.0f);
    });
    clip_.resize(scene.objects.size());
    draws_.clear();
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        const Mesh& mesh = scene.meshes[size_t(o.mesh)];
        if (mesh.indices.empty()) continue;
        raster::transformToClip(pool, view.clipFromWorld * o.worldFromObject, mesh.positions,
                                clip_[i]);
        raster::DrawCall d;
        d.vertices = &clip_[i];
        d.indices = mesh.indices;
        d.cull = raster::CullMode::None;  // open meshes (planes) cast from both sides
        d.drawId = uint32_t(i);
        draws_.push_back(d);
    }
    raster::PassState state;
    state.colorWrite = false;
    if (!draws_.empty())
        rasterizer_.draw(pool, draws_, state, raster::DepthOnlyProgram{}, scratch_);

    // Linear depth from the light, row-major: one 4×4 block (16 lanes) at a time, so the
    // conversion (a division for perspective maps) runs in SIMD; the block's lanes then go to
    // their rows (raster/block.h's lane layout).
    view.depth.resize(size_t(size) * size_t(size));
    const float n = view.zNear, f = view.zFar;
    const bool persp = view.perspective;
    const int tilesX = scratch_.tilesX();
    float* out = view.depth.data();
    pool.parallelFor(scratch_.tileCount(), 1, [&](int64_t tileBegin, int64_t tileEnd) {
        alignas(64) float d[simd::kLanes];
        for (int64_t t = tileBegin; t < tileEnd; ++t) {
            const int ox = int(t % tilesX) * raster::kTileSize;
            const int oy = int(t / tilesX) * raster::kTileSize;
            const float* tile = scratch_.depth(int(t));
            for (int b = 0; b < raster::kBlocksPerTileSide * raster::kBlocksPerTileSide; ++b) {
                const int bx = ox + (b % raster::kBlocksPerTileSide) * raster::kBlockSize;
                const int by = oy + (b / raster::kBlocksPerTileSide) * raster::kBlockSize;
                if (bx >= size || by >= size) continue;
                const FloatL z = simd::load(tile + b * simd::kLanes);
                const FloatL linear = persp
                                          ? (2.0f * n * f) / ((f + n) - (2.0f * z - 1.0f) * (f - n))
                                          : n + z * (f - n);
                simd::store(simd::select(z >= 1.0f, FloatL(kEmpty), linear), d);
                for (int i = 0; i < simd::kLanes; ++i) {
                    const int x = bx + raster::laneX(i), y = by + raster::laneY(i);
                    if (x < size && y < size) out[size_t(y) * size_t(size) + size_t(x)] = d[i];
                }
            }
        }
    });
}

double ShadowMaps::build(const Scene& scene, const ShadowOptions& options, const ThreadPool& pool,
                         const Mat4f* clipFromWorld) {
    Timer timer;
    options_ = options;
    // Keep the old views' storage: maps of the same size are reused frame to frame.
    std::vector<ShadowMap> old = std::move(maps_);
    maps_.clear();
    mapIndex_.assign(scene.lights.size(), -1);
    sampleMaps_.assign(scene.lights.size(), 0);
    multiMaps_ = false;
    casts_.assign(scene.lights.size(), 0);
    const Bounds3f bounds = scene.bounds();
    if (bounds.empty()) return timer.elapsedMs();
    const int size = options.mapSize;
    int shadowed = 0;
    // Renders m's views into the storage of last frame's map at the same position in the list.
    const auto add = [&](ShadowMap&& m) {
        const size_t slot = maps_.size();
        if (slot < old.size())
            for (size_t v = 0; v < m.views.size() && v < old[slot].views.size(); ++v)
                m.views[v].depth.swap(old[slot].views[v].depth);
        for (LightView& v : m.views) renderView(scene, v, pool);
        maps_.push_back(std::move(m));
    };
    for (size_t li = 0; li < scene.lights.size(); ++li) {
        const Light& light = scene.lights[li];
        if (!light.castsShadows || shadowed >= options.maxLights) continue;
        ++shadowed;
        casts_[li] = 1;
        mapIndex_[li] = int(maps_.size());
        if (std::holds_alternative<AreaLight>(light.shape) &&
            options.softShadows == SoftShadows::MultiMap) {
            // One hard cube map per sample of the light (prepareLights' sample points).
            const std::vector<shading::PreparedLight> samples =
                shading::prepareLights({&light, 1}, options.areaSamples);
            for (const shading::PreparedLight& sample : samples) {
                ShadowMap m;
                m.source = int(li);
                m.position = sample.position;
                addCube(m, bounds, options.multiMapSize);
                add(std::move(m));
            }
            sampleMaps_[li] = int(samples.size());
            multiMaps_ = true;
            continue;
        }
        ShadowMap m;
        m.source = int(li);
        if (const auto* d = std::get_if<DirectionalLight>(&light.shape)) {
            m.kind = ShadowMap::Kind::Orthographic;
            const Vec3f dir = normalize(d->direction);
            m.towardsLight = dir * -1.0f;
            const Vec3f c = bounds.center();
            const float radius = std::max(length(bounds.extent()) * 0.5f, 1e-3f);
            LightView v;
            v.size = size;
            v.viewFromWorld = lookAt(c - dir * (2.0f * radius), c, anyUp(dir));
            Bounds3f lb;
            for (int k = 0; k < 8; ++k) lb.expand(v.viewFromWorld.point(bounds.corner(k)));
            // Across the light: the visible part of the scene only (a 1% margin around it).
            float x0, x1, y0, y1;
            if (clipFromWorld && options.fitToView &&
                visibleBoundsAcross(bounds, *clipFromWorld, v.viewFromWorld, x0, x1, y0, y1)) {
                lb.lo.x = std::max(lb.lo.x, x0), lb.hi.x = std::min(lb.hi.x, x1);
                lb.lo.y = std::max(lb.lo.y, y0), lb.hi.y = std::min(lb.hi.y, y1);
                if (lb.lo.x > lb.hi.x || lb.lo.y > lb.hi.y) lb.hi.x = lb.lo.x, lb.hi.y = lb.lo.y;
            }
            const Vec3f pad = lb.extent() * 0.01f + Vec3f(1e-4f);
            lb.lo = lb.lo - pad;
            lb.hi = lb.hi + pad;
            v.zNear = -lb.hi.z;
            v.zFar = -lb.lo.z;
            v.clipFromWorld =
                orthographic(lb.lo.x, lb.hi.x, lb.lo.y, lb.hi.y, v.zNear, v.zFar) * v.viewFromWorld;
            v.texelScale = std::max(lb.extent().x, lb.extent().y) / float(size);
            m.views.push_back(std::move(v));
        } else if (const auto* s = std::get_if<SpotLight>(&light.shape)) {
            m.position = s->position;
            const float angle = s->cone == SpotLight::Cone::OpenGL ? s->cutoffDeg : s->outerDeg;
            if (angle > 85.0f) {
                addCube(m, bounds, size);
            } else {
                m.kind = ShadowMap::Kind::Perspective;
                const Vec3f dir = normalize(s->direction);
                m.views.push_back(perspectiveView(s->position, dir, anyUp(dir),
                                                  std::min(2.0f * angle + 2.0f, 172.0f), bounds,
                                                  size));
            }
        } else if (const auto* pl = std::get_if<PointLight>(&light.shape)) {
            m.position = pl->position;
            addCube(m, bounds, size);
        } else if (const auto* a = std::get_if<AreaLight>(&light.shape)) {
            m.position = a->position;
            m.lightSize = a->shape == AreaLight::Shape::Disk ? 2.0f * a->radius
                                                             : a->halfWidth + a->halfHeight;
            addCube(m, bounds, size);
        }
        add(std::move(m));
    }
    return timer.elapsedMs();
}

FloatL ShadowMaps::visibility(const Vec3L& p, const Vec3L& ng, const shading::PreparedLight& light,
                              const MaskL& active, const IntL& /*pixel*/) const {
    const ShadowMap* m = mapOf(light.source);
    if (!m) return FloatL(1.0f);
    // Multi-map area light: the map rendered from this sample's position.
    const int count = sampleMaps_[size_t(light.source)];
    for (int k = 1; k < count && !(m->position == light.position); ++k) ++m;
    return shadowMapVisibility<FloatL>(*m, options_, p, ng, active);
}

const ShadowMap* ShadowMaps::mapOf(int source) const {
    if (source < 0 || size_t(source) >= mapIndex_.size() || mapIndex_[size_t(source)] < 0)
        return nullptr;
    return &maps_[size_t(mapIndex_[size_t(source)])];
}

size_t ShadowMaps::memoryBytes() const {
    size_t b = 0;
    for (const ShadowMap& m : maps_) b += m.memoryBytes();
    return b + scratch_.memoryBytes();
}

}  // namespace lucerna::shadows
