// The drivers of the ray-traced shadows (see shadow_rays.h for what they compute and why):
// per-point visibility for one light, stratified area-light sampling, and the table of every
// prepared light's visibility for the shading kernel.
#include "raytrace/shadow_rays.h"

#include <algorithm>
#include <cmath>
#include <variant>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "math/sampling.h"

namespace lucerna::raytrace {

namespace {

using simd::FloatL;
using simd::MaskL;
using Vec3L = Vec3T<FloatL>;

// Points per parallel task: a multiple of the lane count, so packs never straddle two tasks.
constexpr int64_t kGrain = 1024;

Vec3f loadPoint(const shading::InputChannels& c, int64_t i) {
    return {c.x[i], c.y[i], c.z[i]};
}

// Lanes i .. i+15 of a channel triple; lanes past `count` read 0 (inactive anyway).
Vec3L loadPack(const shading::InputChannels& c, int64_t i, int64_t count) {
    const int64_t n = count - i;
    if (n >= simd::kLanes)
        return {simd::loadUnaligned(c.x + i), simd::loadUnaligned(c.y + i),
                simd::loadUnaligned(c.z + i)};
    const auto lane = [&](const float* a) {
        return FloatL([&](auto k) { return int64_t(k) < n ? a[i + int64_t(k)] : 0.0f; });
    };
    return {lane(c.x), lane(c.y), lane(c.z)};
}

MaskL firstLanes(int64_t n) {
    return n >= simd::kLanes ? MaskL(true) : simd::maskFromBits((1u << uint32_t(n)) - 1u);
}

void storePack(const FloatL& v, float* out, int64_t i, int64_t count) {
    const int64_t n = std::min<int64_t>(simd::kLanes, count - i);
    if (n == simd::kLanes) {
        simd::storeUnaligned(v, out + i);
        return;
    }
    for (int64_t k = 0; k < n; ++k) out[i + k] = v[size_t(k)];
}

void checkPoints(const ShadowPoints& points) {
    if (points.count < 0) fail("shadow rays: negative point count {}", points.count);
    if (points.count > 0 && !(points.position.x && points.position.y && points.position.z &&
                              points.normal.x && points.normal.y && points.normal.z))
        fail("shadow rays: a position or normal channel is null");
}

// Visibility of `light` for points [begin, end) into out[begin, end).
void hardRange(const EmbreeScene& scene, const ShadowPoints& points, const PreparedLight& light,
               float* out, int64_t begin, int64_t end, RayMode mode) {
    if (mode == RayMode::Single) {
        for (int64_t i = begin; i < end; ++i)
            out[i] = visibility(scene, loadPoint(points.position, i), loadPoint(points.normal, i),
                                light);
        return;
    }
    for (int64_t i = begin; i < end; i += simd::kLanes) {
        const Vec3L p = loadPack(points.position, i, end);
        const Vec3L n = loadPack(points.normal, i, end);
        storePack(visibility(scene, p, n, light, firstLanes(end - i)), out, i, end);
    }
}

// ---------------------------------------------------------------------------------------------
// Area-light sampling.

// The light's frame and shape, as prepareLights builds it: unit normal, u along uAxis made
// perpendicular to it, v = normal × u.
struct AreaFrame {
    AreaLight shape;
    Vec3f normal, u, v;

    Vec3f point(float su, float sv) const {
        if (shape.shape == AreaLight::Shape::Rectangle)
            return shape.position + u * ((2 * su - 1) * shape.halfWidth) +
                   v * ((2 * sv - 1) * shape.halfHeight);
        const Vec2f d = concentricDisk(su, sv);
        return shape.position + u * (d.x * shape.radius) + v * (d.y * shape.radius);
    }
};

AreaFrame areaFrame(const Light& light) {
    const auto* area = std::get_if<AreaLight>(&light.shape);
    if (!area) fail("soft shadows: light '{}' is not an area light", light.name);
    AreaFrame f;
    f.shape = *area;
    if (!(dot(area->normal, area->normal) > 0) || !isFinite(area->normal))
        fail("soft shadows: light '{}': area normal has zero length", light.name);
    f.normal = normalize(area->normal);
    Vec3f u = area->uAxis - f.normal * dot(area->uAxis, f.normal);
    if (!(dot(u, u) > 1e-12f))
        u = std::abs(f.normal.x) < 0.9f ? cross(f.normal, Vec3f{1, 0, 0})
                                        : cross(f.normal, Vec3f{0, 1, 0});
    f.u = normalize(u);
    f.v = cross(f.normal, f.u);
    return f;
}

// The strata: gx × gy cells over the light's (u, v) square, gx ≥ gy.
struct Strata {
    int gx = 1, gy = 1;
    bool subset = false;  // gx·gy > N: N cells chosen at random per point
};

Strata strataFor(int n) {
    Strata s;
    int gy = int(std::floor(std::sqrt(double(n))));
    while (n % gy != 0) --gy;
    s.gy = gy;
    s.gx = n / gy;
    if (s.gx > 2 * s.gy) {
        s.gx = int(std::ceil(std::sqrt(double(n))));
        s.gy = (n + s.gx - 1) / s.gx;
        s.subset = s.gx * s.gy > n;
    }
    return s;
}

// SplitMix64's finaliser: decorrelates neighbouring point indices before they seed PCG32.
uint64_t mix64(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

// The N sample points of point `index` on the light, into xs/ys/zs. `cells` is scratch of
// gx·gy entries.
void samplePoints(const AreaFrame& frame, const Strata& strata, int n, uint64_t seed, int64_t index,
                  std::vector<int>& cells, float* xs, float* ys, float* zs) {
    Rng rng(mix64(seed ^ mix64(uint64_t(index) + 0x9e3779b97f4a7c15ULL)));
    const int total = strata.gx * strata.gy;
    if (strata.subset) {
        cells.resize(size_t(total));
        for (int c = 0; c < total; ++c) cells[size_t(c)] = c;
    }
    for (int j = 0; j < n; ++j) {
        int cell = j;
        if (strata.subset) {  // partial Fisher–Yates: cells[j] is a fresh random cell
            const int pick = j + int(rng.next() % uint32_t(total - j));
            std::swap(cells[size_t(j)], cells[size_t(pick)]);
            cell = cells[size_t(j)];
        }
        const float su = (float(cell % strata.gx) + rng.uniform()) / float(strata.gx);
        const float sv = (float(cell / strata.gx) + rng.uniform()) / float(strata.gy);
        const Vec3f x = frame.point(su, sv);
        xs[j] = x.x, ys[j] = x.y, zs[j] = x.z;
    }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Ray construction (shadow_rays.h explains the offsets). This file is compiled with
// -ffp-contract=off, so the float and lane instances round identically.

namespace detail {

template <class F>
inline Vec3T<F> unitNormal(const Vec3T<F>& ng) {
    using namespace simd;
    return ng * (F(1.0f) / sqrt(max(dot(ng, ng), F(1e-30f))));
}
template <class F>
inline F sideSign(const simd::Mask<F>& positive) {
    return simd::select(positive, F(1.0f), F(-1.0f));
}

// The segment from p (on a surface with unit normal n) to the point `target` (per lane).
// emitter: the unit emitter normal for an area-light point, nullptr for a point or spot light.
template <class F>
inline RayT<F> rayToPoint(const Vec3T<F>& p, const Vec3T<F>& n, const Vec3T<F>& target,
                          const Vec3f* emitter, float triangleScale) {
    using namespace simd;
    const F zero(0.0f);
    const F deltaP = offsetDistance(p, triangleScale);
    const F deltaT = offsetDistance(target, triangleScale);
    const F height = dot(n, target - p);  // the target over p's tangent plane
    const F side = sideSign<F>(height >= zero);
    const Vec3T<F> origin = p + n * (side * deltaP);
    Vec3T<F> end;
    F shorten;
    if (emitter) {
        // Off the emitter, on the receiver's side of it.
        const Vec3T<F> m = shading::broadcast<F>(*emitter);
        end = target + m * (sideSign<F>(dot(m, origin - target) >= zero) * deltaT);
        shorten = zero;
    } else {
        // A light on p's tangent plane (within the offsets): lift the segment parallel to it.
        const F lift = select(max(height, -height) <= deltaP + deltaT, side * deltaP, zero);
        end = target + n * lift;
        shorten = deltaT;
    }
    const Vec3T<F> d = end - origin;
    const F dist = sqrt(dot(d, d));
    RayT<F> ray;
    ray.origin = origin;
    ray.direction = d * (F(1.0f) / max(dist, F(1e-30f)));
    ray.tnear = zero;
    ray.tfar = dist - shorten;
    return ray;
}

}  // namespace detail

template <class F>
LUCERNA_FLATTEN RayT<F> shadowRay(const Vec3T<F>& p, const Vec3T<F>& ng, const PreparedLight& light,
                                  float triangleScale) {
    const Vec3T<F> n = detail::unitNormal(ng);
    if (light.kind == PreparedLight::Kind::Directional) {
        const Vec3T<F> l = shading::broadcast<F>(light.position);
        const F side = detail::sideSign<F>(dot(n, l) >= F(0.0f));
        RayT<F> ray;
        ray.origin = p + n * (side * offsetDistance(p, triangleScale));
        ray.direction = l;
        ray.tnear = F(0.0f);
        ray.tfar = F(std::numeric_limits<float>::infinity());
        return ray;
    }
    const bool area = light.cone == PreparedLight::Cone::Lambert;
    return detail::rayToPoint(p, n, shading::broadcast<F>(light.position),
                              area ? &light.axis : nullptr, triangleScale);
}

template <class F>
LUCERNA_FLATTEN RayT<F> shadowRayToArea(const Vec3T<F>& p, const Vec3T<F>& ng,
                                        const Vec3T<F>& lightPoint, Vec3f emitter,
                                        float triangleScale) {
    return detail::rayToPoint(p, detail::unitNormal(ng), lightPoint, &emitter, triangleScale);
}

template Ray shadowRay(const Vec3T<float>&, const Vec3T<float>&, const PreparedLight&, float);
template RayL shadowRay(const Vec3L&, const Vec3L&, const PreparedLight&, float);
template Ray shadowRayToArea(const Vec3T<float>&, const Vec3T<float>&, const Vec3T<float>&, Vec3f,
                             float);
template RayL shadowRayToArea(const Vec3L&, const Vec3L&, const Vec3L&, Vec3f, float);

// ---------------------------------------------------------------------------------------------

float visibility(const EmbreeScene& scene, Vec3f p, Vec3f ng, const PreparedLight& light) {
    const Vec3T<float> pp = shading::broadcast<float>(p), nn = shading::broadcast<float>(ng);
    if (!isSurface(pp, nn)) return 1.0f;
    const Ray ray = shadowRay(pp, nn, light, scene.triangleScale());
    if (!(ray.tfar > ray.tnear)) return 1.0f;
    return scene.occluded(ray) ? 0.0f : 1.0f;
}

FloatL visibility(const EmbreeScene& scene, const Vec3L& p, const Vec3L& ng,
                  const PreparedLight& light, const MaskL& active) {
    MaskL valid = active && isSurface(p, ng);
    if (simd::none(valid)) return FloatL(1.0f);
    const RayL ray = shadowRay(p, ng, light, scene.triangleScale());
    valid = valid && (ray.tfar > ray.tnear);
    const MaskL blocked = scene.occluded(ray, valid);
    return simd::select(blocked, FloatL(0.0f), FloatL(1.0f));
}

void hardShadows(const EmbreeScene& scene, const ShadowPoints& points, const PreparedLight& light,
                 std::span<float> out, const ThreadPool& pool, RayMode mode) {
    checkPoints(points);
    if (int64_t(out.size()) != points.count)
        fail("hard shadows: output has {} entries for {} points", out.size(), points.count);
    pool.parallelFor(points.count, kGrain, [&](int64_t begin, int64_t end) {
        hardRange(scene, points, light, out.data(), begin, end, mode);
    });
}

void softShadows(const EmbreeScene& scene, const ShadowPoints& points, const Light& areaLight,
                 const SoftShadowOptions& options, std::span<float> out, const ThreadPool& pool) {
    checkPoints(points);
    const AreaFrame frame = areaFrame(areaLight);
    const int n = options.samples;
    if (n < 1 || n > kMaxSoftSamples)
        fail("soft shadows: {} samples per point (expected 1 to {})", n, kMaxSoftSamples);
    if (int64_t(out.size()) != points.count)
        fail("soft shadows: output has {} entries for {} points", out.size(), points.count);
    const Strata strata = strataFor(n);
    const float scale = scene.triangleScale();
    const float invN = 1.0f / float(n);

    pool.parallelFor(points.count, kGrain, [&](int64_t begin, int64_t end) {
        // Scratch per task: the sample points of one receiver, padded to whole packs.
        const size_t padded = size_t((n + simd::kLanes - 1) / simd::kLanes * simd::kLanes);
        std::vector<float> xs(padded), ys(padded), zs(padded);
        std::vector<int> cells;
        for (int64_t i = begin; i < end; ++i) {
            const Vec3f p = loadPoint(points.position, i), ng = loadPoint(points.normal, i);
            if (!isSurface(shading::broadcast<float>(p), shading::broadcast<float>(ng))) {
                out[size_t(i)] = 1.0f;
                continue;
            }
            samplePoints(frame, strata, n, options.seed, i, cells, xs.data(), ys.data(), zs.data());
            int visible = 0;
            if (options.mode == RayMode::Single) {
                const Vec3T<float> pp = shading::broadcast<float>(p);
                const Vec3T<float> nn = shading::broadcast<float>(ng);
                for (int j = 0; j < n; ++j) {
                    const Ray ray = shadowRayToArea(pp, nn, Vec3T<float>{xs[j], ys[j], zs[j]},
                                                    frame.normal, scale);
                    visible += !(ray.tfar > ray.tnear) || !scene.occluded(ray);
                }
            } else {
                const Vec3L pp = shading::broadcast<FloatL>(p);
                const Vec3L nn = shading::broadcast<FloatL>(ng);
                for (int j = 0; j < n; j += simd::kLanes) {
                    const Vec3L x{simd::loadUnaligned(xs.data() + j),
                                  simd::loadUnaligned(ys.data() + j),
                                  simd::loadUnaligned(zs.data() + j)};
                    const RayL ray = shadowRayToArea(pp, nn, x, frame.normal, scale);
                    const MaskL lanes = firstLanes(n - j);
                    const MaskL traced = lanes && (ray.tfar > ray.tnear);
                    const MaskL blocked = scene.occluded(ray, traced);
                    visible += simd::popcount(lanes) - simd::popcount(blocked);
                }
            }
            out[size_t(i)] = float(visible) * invN;
        }
    });
}

void sampleShadows(const EmbreeScene& scene, const ShadowPoints& points,
                   std::span<const PreparedLight> lights, std::span<float> out,
                   const ThreadPool& pool) {
    checkPoints(points);
    const int64_t count = points.count;
    if (int64_t(out.size()) != int64_t(lights.size()) * count)
        fail("sample shadows: output has {} entries for {} lights × {} points", out.size(),
             lights.size(), count);
    // Over point ranges, every light per range: the range's points stay in cache and each pack
    // of 16 rays shares one light (coherent).
    pool.parallelFor(count, kGrain, [&](int64_t begin, int64_t end) {
        for (size_t k = 0; k < lights.size(); ++k)
            hardRange(scene, points, lights[k], out.data() + int64_t(k) * count, begin, end,
                      RayMode::Packet16);
    });
}

}  // namespace lucerna::raytrace
