// Recursive ray tracing (`--method whitted`) and, on the same tracer, distributed ray tracing
// (`--method distributed`, distributed.h).
//
// Source: T. Whitted, "An Improved Illumination Model for Shaded Display", CACM 23(6), 1980;
// the lecture's recursive model: at every hit the local Phong model (with shadow rays), plus
// (4) the reflected light mR·L(r) and (5) the refracted light (1 − opacity)·L(t):
//   L(ray) = f·[I_local + mR·L(reflect(d, n)) + (1 − opacity)·L(refract(d, n, η))]
//            + (1 − f)·fog colour,
// where f is the fog factor of the segment (the raster path's formulas, the segment's length as
// its distance; from the camera the raster path's own distance), I_local the lecture's equation
// evaluated by shading::shade — the function the raster pipelines call — at the settings'
// shading frequency (Gouraud and flat: the raster path's lit vertex and face colours,
// interpolated or held), with ray-traced shadows (hard for point, spot and directional lights;
// an area light by its fixed samples, as the raster path lights it). A ray that escapes returns
// the background, unfogged, as the raster path clears to it.
// Refraction: Snell's law with η = 1/ior entering the object and ior leaving it (the side the
// vertex normals point to is outside); total internal reflection sends the transmitted part
// into the reflected ray. `--fresnel` replaces the fixed split on refracting surfaces by
// Schlick's approximation F(θ) = F0 + (1 − F0)(1 − cos θ)⁵, F0 = ((n₁ − n₂)/(n₁ + n₂))²
// (C. Schlick, "An Inexpensive BRDF Model for Physically-based Rendering", CGF 13(3), 1994):
// reflected mR + T·F, transmitted T·(1 − F) of the material's T = 1 − opacity.
// Parameters: --max-depth (generations of reflected/refracted rays, default 6), --ray-cutoff
// (a ray whose weight falls below it is not traced: Hall & Greenberg's adaptive depth
// control), --spp (1: the pixel centre; more: stratified Sobol points with --filter).
// Cost: per pixel one primary ray, one shadow ray per prepared light at each hit, and up to two
// children per hit (a tree of ≤ 2^depth rays, pruned by the cut-off). Rays travel in packets of
// 16 (rtcIntersect16 / rtcOccluded16: a 4×4 block of primary rays, then the secondary rays of a
// 16×16 tile gathered generation by generation), hits are shaded 16 at a time by the
// lane-generic kernel. No allocation per ray: each thread keeps its queues.
// Determinism: a tile's rays are traced and summed in a fixed order, and every random number
// is a function of (pixel, sample, dimension); the image is the same for any thread count.
#pragma once

#include <cstdint>

#include "core/parallel.h"
#include "global/accumulation.h"
#include "global/trace_scene.h"

namespace lucerna::global {

// Adds samples [first, first + count) of every pixel to `acc` (sized to the settings' width and
// height); distributed = true samples what Whitted's method fixes (distributed.h).
void traceRecursive(const TraceScene& scene, bool distributed, uint32_t first, uint32_t count,
                    Accumulation& acc, const ThreadPool& pool, TraceCounters& counters);

// Schlick's reflectance for a ray arriving at cos θ = cosIncident from a medium of index n1
// onto one of index n2 (total internal reflection: 1).
float schlickReflectance(float cosIncident, float n1, float n2);

// Snell's law: the refracted direction of unit `d` at unit normal `n` (facing the incident side,
// d·n < 0) for η = n1/n2; false at total internal reflection.
bool refractDirection(Vec3f d, Vec3f n, float eta, Vec3f& out);

}  // namespace lucerna::global
