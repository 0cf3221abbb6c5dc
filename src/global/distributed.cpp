#include "global/distributed.h"

#include <cmath>

#include "raytrace/shadow_rays.h"

namespace lucerna::global {

Vec3f sampleLobe(Vec3f axis, float shininess, Vec2f u) {
    if (!(shininess > 0) || shininess >= kMirrorShininess) return axis;
    const float cosA = std::pow(1.0f - u.x, 1.0f / (shininess + 1.0f));
    const float sinA = std::sqrt(std::max(0.0f, 1.0f - cosA * cosA));
    const float phi = 2.0f * kPi * u.y;
    const Vec3f t = std::abs(axis.x) < 0.9f ? normalize(cross(axis, Vec3f{1, 0, 0}))
                                            : normalize(cross(axis, Vec3f{0, 1, 0}));
    const Vec3f b = cross(axis, t);
    return normalize(t * (sinA * std::cos(phi)) + b * (sinA * std::sin(phi)) + axis * cosA);
}

std::vector<shading::PreparedLight> pointLikeLights(std::span<const shading::PreparedLight> lights,
                                                    const Scene& scene) {
    std::vector<shading::PreparedLight> out;
    for (const shading::PreparedLight& l : lights)
        if (!std::holds_alternative<AreaLight>(scene.lights[size_t(l.source)].shape))
            out.push_back(l);
    return out;
}

std::vector<SampledArea> areaLights(const Scene& scene) {
    std::vector<SampledArea> out;
    for (size_t i = 0; i < scene.lights.size(); ++i)
        if (std::holds_alternative<AreaLight>(scene.lights[i].shape))
            out.push_back({int(i), shading::areaSurface(scene.lights[i])});
    return out;
}

Vec3L sampledAreaLight(const TraceScene& scene, std::span<const SampledArea> areas,
                       const SurfaceHits& hits, const int* pixel, const uint32_t* sample,
                       uint32_t pair, int64_t& shadowRays) {
    constexpr int L = simd::kLanes;
    const pipelines::ShadingContext& ctx = scene.context();
    const raytrace::EmbreeScene& embree = scene.embree();
    const uint32_t seed = uint32_t(scene.settings().trace.seed);
    const uint32_t bits = simd::bitsFromMask(hits.hit);
    const shading::SurfaceT<FloatL>& s = hits.surface;
    const FloatL zero(0.0f);
    Vec3L total{zero, zero, zero};
    if (!bits) return total;
    const auto at = [](const Vec3L& v, int i) {
        return shading::Vec3T<float>{v.x[i], v.y[i], v.z[i]};
    };
    for (size_t k = 0; k < areas.size(); ++k) {
        const Light& light = scene.scene().lights[size_t(areas[k].source)];
        // Per lane: one point on the light and the light it gives there, unshadowed (the
        // kernel on the lane's point with that point as its one light).
        alignas(64) float lx[L] = {}, ly[L] = {}, lz[L] = {}, r[L] = {}, g[L] = {}, b[L] = {};
        uint32_t lit = 0;
        for (int i = 0; i < L; ++i) {
            if (!((bits >> i) & 1u)) continue;
            const shading::SurfaceT<float> point{
                at(s.position, i), at(s.normal, i),   at(s.view, i), at(s.ambient, i),
                at(s.diffuse, i),  at(s.specular, i), {0, 0, 0},     s.shininess[i]};
            const Vec2f u =
                PixelSequence(uint32_t(pixel[i]), seed).point2(sample[i], pair + uint32_t(k));
            const Vec3f y = areas[k].surface.point(u);
            const shading::PreparedLight one =
                shading::prepareAreaSample(light, areas[k].source, y, 1.0f);
            const Vec3f c = toVec3f(ctx.selected(shading::shade(
                point, Color3f{0.0f}, std::span<const shading::PreparedLight>(&one, 1),
                ctx.specular, true, shading::LightLoop::OneByOne)));
            lx[i] = y.x, ly[i] = y.y, lz[i] = y.z, r[i] = c.x, g[i] = c.y, b[i] = c.z;
            if (maxComponent(c) > 0) lit |= 1u << i;
        }
        if (!lit) continue;
        FloatL visible(1.0f);
        if (ctx.shadows && ctx.shadows->casts(areas[k].source)) {
            // One packet of shadow rays to the lanes' points.
            const MaskL active = simd::maskFromBits(lit);
            const Vec3L y{simd::load<FloatL>(lx), simd::load<FloatL>(ly), simd::load<FloatL>(lz)};
            const raytrace::RayL ray = raytrace::shadowRayToArea(
                hits.position, hits.geometric, y, areas[k].surface.normal, embree.triangleScale());
            const MaskL valid = active && (ray.tfar > ray.tnear);
            visible = simd::select(embree.occluded(ray, valid, false), zero, FloatL(1.0f));
            shadowRays += simd::popcount(valid);
        }
        total = total + Vec3L{simd::load<FloatL>(r), simd::load<FloatL>(g), simd::load<FloatL>(b)} *
                            visible;
    }
    return total;
}

}  // namespace lucerna::global
