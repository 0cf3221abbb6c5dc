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
    const bool shadowed = ctx.shadows != nullptr;
    float r[L] = {}, g[L] = {}, b[L] = {};
    const uint32_t bits = simd::bitsFromMask(hits.hit);
    const shading::SurfaceT<FloatL>& s = hits.surface;
    for (int i = 0; i < L; ++i) {
        if (!((bits >> i) & 1u)) continue;
        const auto at = [&](const Vec3L& v) {
            return shading::Vec3T<float>{v.x[i], v.y[i], v.z[i]};
        };
        shading::SurfaceT<float> point{at(s.position), at(s.normal),   at(s.view), at(s.ambient),
                                       at(s.diffuse),  at(s.specular), {0, 0, 0},  s.shininess[i]};
        const Vec3f p = toVec3f(point.position),
                    ng{hits.geometric.x[i], hits.geometric.y[i], hits.geometric.z[i]};
        const PixelSequence sequence(uint32_t(pixel[i]), seed);
        for (size_t k = 0; k < areas.size(); ++k) {
            const Light& light = scene.scene().lights[size_t(areas[k].source)];
            const Vec2f u = sequence.point2(sample[i], pair + uint32_t(k));
            const shading::PreparedLight one =
                shading::prepareAreaSample(light, areas[k].source, areas[k].surface.point(u), 1.0f);
            const std::span<const shading::PreparedLight> list(&one, 1);
            const shading::ShadeTerms<float> t = shading::shade(
                point, Color3f{0.0f}, list, ctx.specular, true, shading::LightLoop::OneByOne);
            Vec3f c = toVec3f(ctx.selected(t));
            if (!(maxComponent(c) > 0)) continue;
            if (shadowed && ctx.shadows->casts(areas[k].source)) {
                ++shadowRays;
                c = c * raytrace::visibility(embree, p, ng, one);
            }
            r[i] += c.x, g[i] += c.y, b[i] += c.z;
        }
    }
    return {FloatL([&](auto i) { return r[i]; }), FloatL([&](auto i) { return g[i]; }),
            FloatL([&](auto i) { return b[i]; })};
}

}  // namespace lucerna::global
