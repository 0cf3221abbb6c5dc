// Path tracing (`--method path`): the physically based reference. See path_tracer.cpp's opening
// comment for the estimator, its sources, its parameters and its cost.
#pragma once

#include <cstdint>

#include "core/parallel.h"
#include "global/accumulation.h"
#include "global/trace_scene.h"

namespace lucerna::global {

// Adds samples [first, first + count) of every pixel to `acc` (sized to the settings' width and
// height): the radiance of one path per sample, unclamped.
void tracePaths(const TraceScene& scene, uint32_t first, uint32_t count, Accumulation& acc,
                const ThreadPool& pool, TraceCounters& counters);

// The path tracer's BRDF: energy-conserving normalised Phong (Lafortune & Willems 1994),
//   f(wo, wi) = mD/π + mS·(h + 2)/(2π)·cos^h α,   cos α = max(r·wi, 0), r = 2(n·wo)n − wo,
// with mD, mS scaled down together where mD + mS exceeds 1 in some channel. Sampled as a
// mixture: the diffuse lobe (cosine-weighted about n) with probability pDiffuse, the specular
// lobe (cos^h α about r) otherwise; pdf() is the mixture's density in solid angle.
struct PhongBrdf {
    Color3f diffuse{0.0f}, specular{0.0f};  // after the energy scaling
    float shininess = 0.0f;
    float pDiffuse = 1.0f;  // max channel of mD over max(mD) + max(mS); 1 when both are 0

    // mD, mS as the material gives them (clamped to ≥ 0), h ≥ 0.
    static PhongBrdf make(Color3f mD, Color3f mS, float h);
    bool black() const { return !(maxComponent(diffuse) > 0) && !(maxComponent(specular) > 0); }
    // f for unit n, wo (towards the viewer) and wi (towards the light); 0 below the surface.
    Color3f eval(Vec3f n, Vec3f wo, Vec3f wi) const;
    // The mixture's pdf of wi (solid angle); 0 below the surface.
    float pdf(Vec3f n, Vec3f wo, Vec3f wi) const;
    // A direction from u ∈ [0, 1)² and the lobe choice uLobe ∈ [0, 1); false where it falls
    // below the surface (the sample carries nothing).
    bool sample(Vec3f n, Vec3f wo, Vec2f u, float uLobe, Vec3f& wi) const;
};

// The exact unpolarised Fresnel reflectance of a dielectric interface for a ray arriving at
// cos θ = cosIncident from a medium of index n1 onto one of index n2 (total internal
// reflection: 1).
float fresnelDielectric(float cosIncident, float n1, float n2);

}  // namespace lucerna::global
