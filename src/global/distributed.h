// Distributed (stochastic) ray tracing (`--method distributed`): Whitted's tracer (whitted.h)
// with the integrals it fixes sampled instead, each from its own dimensions of a pixel's
// sample sequence (sample_sequence.h):
//   - the pixel area, by the pixel filter (--filter box|tent|gaussian): antialiasing;
//   - the lens, by a thin-lens camera (Camera::aperture, focus_distance): depth of field;
//   - an area light's surface, one uniformly drawn point per light and sample, lit like one of
//     the raster path's fixed samples but carrying the whole light, with its own shadow ray:
//     soft shadows whose umbra and penumbra converge to the visible-area fraction;
//   - the reflected and refracted directions, from a Phong lobe cos^h about the mirror or the
//     refracted direction (h the material's shininess; 0 or above kMirrorShininess: the exact
//     direction): glossy reflection and refraction.
// Source: R. Cook, T. Porter, L. Carpenter, "Distributed Ray Tracing", SIGGRAPH 1984; the
// lobe's sampling: E. Lafortune, Y. Willems, "Using the Modified Phong Reflectance Model for
// Physically Based Rendering", 1994 (cos^h about an axis: cos α = u^(1/(h+1))).
// Parameters: --spp (default 16), --filter, the camera's aperture and focus_distance.
// Cost: Whitted's per sample, with one scalar shadow ray per area light and hit instead of one
// per fixed sample; the error falls as 1/√spp.
#pragma once

#include <span>

#include "global/sample_sequence.h"
#include "global/trace_scene.h"

namespace lucerna::global {

// Shininess from which a lobe is taken as a perfect mirror.
inline constexpr float kMirrorShininess = 1e4f;

// A direction of the lobe cos^h α about the unit `axis`, from u ∈ [0, 1)².
Vec3f sampleLobe(Vec3f axis, float shininess, Vec2f u);

// The prepared lights without the area lights' fixed samples (distributed ray tracing samples
// those itself).
std::vector<shading::PreparedLight> pointLikeLights(std::span<const shading::PreparedLight> lights,
                                                    const Scene& scene);

// The scene's area lights as sampled surfaces: their index in Scene::lights and frame.
struct SampledArea {
    int source = 0;
    shading::AreaSurface surface;
};
std::vector<SampledArea> areaLights(const Scene& scene);

// The area lights' direct light at the hits (all terms but emission and the scene ambient),
// each light from one point drawn from pair `pair` + k of each lane's sequence, with its own
// shadow ray; pixel and sample per lane. Adds the shadow rays traced to `shadowRays`.
Vec3L sampledAreaLight(const TraceScene& scene, std::span<const SampledArea> areas,
                       const SurfaceHits& hits, const int* pixel, const uint32_t* sample,
                       uint32_t pair, int64_t& shadowRays);

}  // namespace lucerna::global
