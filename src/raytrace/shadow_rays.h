// Ray-traced shadows, the ground truth: exact hard shadows from point, spot and
// directional lights (one shadow ray per point per light) and soft shadows from area lights
// (N stratified shadow rays per point over the light's area: umbra 0, penumbra in between).
// The other shadow techniques (shadow maps, the irregular z-buffer, shadow volumes) are tested
// against this.
//
// What it computes: the visibility V(p, x) ∈ {0, 1} of a light position x (or direction) from a
// surface point p with geometric normal ng — 1 when the open segment between them crosses no
// triangle of the scene. Area lights: the fraction of N points on the light that are visible,
// an unbiased estimate of ∫_A V dA / A (area-uniform; the emitter's cosine and distance terms
// belong to the illumination model, not to visibility).
//
// Sources: T. Whitted, "An Improved Illumination Model for Shaded Display", CACM 1980 (shadow
// rays); R. Cook, T. Porter, L. Carpenter, "Distributed Ray Tracing", SIGGRAPH 1984 (soft
// shadows by sampling the light); C. Wächter, N. Binder, "A Fast and Robust Method for Avoiding
// Self-Intersection", Ray Tracing Gems (2019) ch. 6 (offsets in units of the coordinates' ULPs);
// P. Shirley, K. Chiu, "A Low Distortion Map Between Disk and Square", JGT 1997 (disk strata);
// the lecture (../shared/000_e8a1beb47fc5c1f1.txt, "Stíny": hard shadow, umbra and penumbra).
//
// Robust ray ends (no fixed epsilon). Both ends of a shadow ray sit on surfaces whose computed
// positions carry rounding error, and Embree's triangle test rounds too. Two error sources, each
// bounded relative to a length:
//   - p itself (interpolated in a rasterizer, or rebuilt from a hit's barycentrics): off the true
//     surface by a few ULPs of its largest coordinate |p|∞ (Wächter & Binder's observation);
//   - Embree's watertight test (RTC_SCENE_FLAG_ROBUST) translates the triangle to the ray origin
//     and its signed distance to the plane is off by a few ULPs of the triangle's size, bounded
//     by EmbreeScene::triangleScale() (the largest side of any triangle's bounding box).
// So the origin moves along ng, to the side facing the light, by
//     δ(p) = 2⁻¹⁶ · (|p|∞ + triangleScale)
// that is 128–256 ULPs of |p|∞ plus 2⁻¹⁶ of the largest triangle (Wächter & Binder use 256 ULPs
// per component; here the offset is one float distance along ng, which keeps it normal to the
// surface and is the same code for scalars and lanes). The far end: point and spot lights stop
// δ(x) short of the light (tfar = |x − o| − δ(x)), so a light on a surface is not hidden by that
// surface; area-light samples instead move δ(x) off the emitter along its normal, on the side of
// the receiver, so a light flush with a ceiling (or an emissive quad modelling it) never blocks
// itself. A point or spot light within δ(p) + δ(x) of p's tangent plane is taken to lie on it
// and the whole segment is lifted by δ(p) (a light on the receiving wall: grazing, n·l = 0).
// Directional lights: tfar = ∞. Only occluders within δ of either end are ignored — 1.5e-5 of
// the scene's size, far below a pixel.
//
// Shading normals and the terminator: visibility uses only the geometric normal, because it is
// a property of the geometry that every other technique must reproduce. A point whose face turns
// away from the light (ng·l < 0) is traced from the back side and, on a closed mesh, meets the
// mesh itself: it is in shadow even where an interpolated shading normal still faces the light.
// On a coarse mesh this gives the faceted "shadow terminator" line; it is the true shadow of
// that mesh, and this module does not hide it (finer tessellation does). The shading kernel's
// max(n·l, 0) fades diffuse light to zero towards the same line.
//
// Parameters and units: positions in world units; normals need not be unit length (normalised
// here); a zero or non-finite normal or a non-finite position marks a non-surface point
// (background in a G-buffer): visibility 1, no ray. Soft shadows: `samples` N ∈ [1, 4096] per
// point, jittered on a gx × gy grid over the light's (u, v) square (gx·gy = N when N has a
// divisor pair within a factor 2, e.g. 16 = 4×4, 32 = 8×4; otherwise N distinct cells of a
// ⌈√N⌉-wide grid chosen at random per point), mapped to a disk by Shirley–Chiu; the random
// numbers come from PCG32 seeded by (seed, point index), so a point's result never depends on
// the thread count or on how the points are split. A straight shadow edge parallel to a grid
// axis is estimated within 1/gx (one column of strata straddles it).
//
// Artifacts: none by design (no acne, no peter-panning, no light leaks) beyond the δ bands
// above; the soft-shadow estimate is noisy at N samples (standard error ≤ 0.5/√N, less with
// stratification). intersect()-based points near a silhouette can fall on either side of it.
//
// Cost (bench/raytrace_bench.cpp, atrium: 205,704 triangles, 843,298 receivers from 1280×720
// first hits, Zen 5, AVX-512): per CPU-second of one thread, 25 M hard shadow rays/s to a point
// light in 16-ray packets (7.3 M/s one ray per call), 34 M/s to the sun, 33 M/s for a rectangle
// light at N = 16; docs/techniques/raytraced-shadows.md has the wall-clock table.
// CLI flag: none yet (the pipelines will select it as `--shadows raytraced`).
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <type_traits>

#include "core/parallel.h"
#include "raytrace/embree_scene.h"
#include "scene/light.h"
#include "shading/fast_math.h"
#include "shading/illumination.h"
#include "simd/simd.h"

namespace lucerna::raytrace {

using shading::PreparedLight;

// 2⁻¹⁶: the relative size of the ray-end offsets (see above).
inline constexpr float kOffsetRelative = 1.0f / 65536.0f;
inline constexpr int kMaxSoftSamples = 4096;

// Surface points in SoA (a G-buffer's position and geometric-normal channels). The arrays need
// no alignment.
struct ShadowPoints {
    shading::InputChannels position, normal;
    int64_t count = 0;
};

// How the drivers trace: 16 coherent rays per rtcOccluded16 call, or one ray per call. The
// answers are the same (tests/raytrace_test.cpp); the packets are faster for coherent rays.
enum class RayMode { Packet16, Single };

struct SoftShadowOptions {
    int samples = 16;   // N per point, in [1, kMaxSoftSamples]
    uint64_t seed = 0;  // with the point index, seeds each point's PCG32
    RayMode mode = RayMode::Packet16;
};

// ---------------------------------------------------------------------------------------------
// Ray construction, generic in the lane type F (float or simd::FloatL).

// δ(x) = 2⁻¹⁶·(|x|∞ + triangleScale), in world units.
template <class F>
inline F offsetDistance(const Vec3T<F>& x, float triangleScale) {
    using simd::max;
    const F m = max(max(max(x.x, -x.x), max(x.y, -x.y)), max(x.z, -x.z));
    return F(kOffsetRelative) * (m + F(triangleScale));
}
inline float offsetDistance(Vec3f x, float triangleScale) {
    return offsetDistance(shading::broadcast<float>(x), triangleScale);
}

// Lanes that hold a surface point: finite position, non-zero finite normal.
template <class F>
inline simd::Mask<F> isSurface(const Vec3T<F>& p, const Vec3T<F>& ng) {
    const F big(std::numeric_limits<float>::max());
    const F n2 = dot(ng, ng);
    return (p.x * 0.0f == F(0.0f)) && (p.y * 0.0f == F(0.0f)) && (p.z * 0.0f == F(0.0f)) &&
           (n2 > F(0.0f)) && (n2 <= big);
}

// The shadow ray from p (geometric normal ng, any length) to a prepared light: directional
// (towards −direction, tfar = ∞), point or spot (to its position), or one area-light sample
// (Cone::Lambert: its axis is the emitter normal). Not meaningful for non-surface lanes.
// Instantiated for float and simd::FloatL in shadow_rays.cpp, which is compiled without FMA
// contraction: the lane and scalar rays are bit-identical, so packets and single rays agree.
template <class F>
RayT<F> shadowRay(const Vec3T<F>& p, const Vec3T<F>& ng, const PreparedLight& light,
                  float triangleScale);
// The shadow ray from p to a point on an area light with unit emitter normal `emitter`.
template <class F>
RayT<F> shadowRayToArea(const Vec3T<F>& p, const Vec3T<F>& ng, const Vec3T<F>& lightPoint,
                        Vec3f emitter, float triangleScale);

extern template Ray shadowRay(const Vec3T<float>&, const Vec3T<float>&, const PreparedLight&,
                              float);
extern template RayL shadowRay(const Vec3T<simd::FloatL>&, const Vec3T<simd::FloatL>&,
                               const PreparedLight&, float);
extern template Ray shadowRayToArea(const Vec3T<float>&, const Vec3T<float>&, const Vec3T<float>&,
                                    Vec3f, float);
extern template RayL shadowRayToArea(const Vec3T<simd::FloatL>&, const Vec3T<simd::FloatL>&,
                                     const Vec3T<simd::FloatL>&, Vec3f, float);

// ---------------------------------------------------------------------------------------------
// Visibility of one prepared light: 1 lit, 0 in shadow; non-surface points (and, for lanes,
// lanes outside `active`) get 1 without a ray. The lane version is what a fragment program
// calls with its FloatL pack.
float visibility(const EmbreeScene& scene, Vec3f p, Vec3f ng, const PreparedLight& light);
simd::FloatL visibility(const EmbreeScene& scene, const Vec3T<simd::FloatL>& p,
                        const Vec3T<simd::FloatL>& ng, const PreparedLight& light,
                        const simd::MaskL& active);

// Hard shadows: out[i] = visibility of `light` from point i (0 or 1). Parallel over points;
// throws lucerna::Error when out.size() != points.count.
void hardShadows(const EmbreeScene& scene, const ShadowPoints& points, const PreparedLight& light,
                 std::span<float> out, const ThreadPool& pool, RayMode mode = RayMode::Packet16);

// Soft shadows of an area light (a Light whose shape is AreaLight, rectangle or disk): out[i] =
// the visible fraction of N stratified points on the light, in [0, 1], in steps of 1/N.
// Throws lucerna::Error for another light shape, a zero emitter normal, N outside
// [1, kMaxSoftSamples] or out.size() != points.count.
void softShadows(const EmbreeScene& scene, const ShadowPoints& points, const Light& areaLight,
                 const SoftShadowOptions& options, std::span<float> out, const ThreadPool& pool);

// Visibility of every prepared light — an area light's fixed sample points included, as the
// rasterizer shades them — light-major: out[k·count + i] for light k and point i (0 or 1).
// Throws lucerna::Error when out.size() != lights.size()·points.count.
void sampleShadows(const EmbreeScene& scene, const ShadowPoints& points,
                   std::span<const PreparedLight> lights, std::span<float> out,
                   const ThreadPool& pool);

// The illumination kernel's Shadow callback over sampleShadows' table (illumination.h:
// shadow(k) is the factor of prepared light k for every lane): the lanes hold points
// first, first + 1, ...; lanes past `count` read 1.
template <class F>
struct ShadowLookup {
    const float* factors = nullptr;  // light-major, as sampleShadows writes it
    int64_t count = 0;               // points per light
    int64_t first = 0;               // the point of lane 0

    F operator()(int k) const {
        const float* row = factors + int64_t(k) * count + first;
        if constexpr (std::is_same_v<F, float>) {
            return *row;
        } else {
            const int64_t n = count - first;
            if (n >= simd::kLanes) return simd::loadUnaligned(row);
            return F([&](auto i) { return int64_t(i) < n ? row[int64_t(i)] : 1.0f; });
        }
    }
};

}  // namespace lucerna::raytrace
