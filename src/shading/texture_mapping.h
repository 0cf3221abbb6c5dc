// Texture mapping functions for objects without UVs (Material::mapping):
// planar, cylindrical, spherical and box projection of the object-space position, generic in
// the lane type F (float or simd::FloatL). Each takes the object-space position p, the
// object-space normal n and the object's bounds, and returns (u, v) with the sampler's
// convention (origin lower left, v up; texture_sampler.h).
//
// Source: the lecture's "mapping functions" (two-part mapping: an intermediate surface, then
// the object onto it); E. Bier, K. Sloan, "Two-Part Texture Mappings", IEEE CG&A 1986.
//
// Normalisation: q = (p − bounds.lo) / extent per axis, so q ∈ [0, 1]³ inside the bounds; an axis
// with extent ≤ 1e-30 has q = 0 on it; empty bounds are treated as [−1, 1]³. The angular maps
// use d = (p − centre) · 2/extent, so an ellipsoid maps like a sphere.
//
// Formulas (world y is up; each projection reads unmirrored when seen from outside):
//  - Planar, onto the xz plane, seen from above (+y) with x to the right and −z up the image:
//      u = q.x,  v = 1 − q.z.
//    No seam inside the bounds; outside them uv leaves [0, 1] and the wrap mode decides.
//    Surfaces parallel to y (vertical walls) smear one texel row: the projection's blind side.
//  - Cylindrical, about the y axis through the centre:
//      u = atan2(d.x, d.z)/2π + ½,  v = q.y.
//    u = ½ faces +z and increases towards +x (to the right seen from +z; counter-clockwise
//    seen from above). Seam: the half-plane x = 0, z < 0 (behind), where u jumps from 1 to 0.
//    Singularity: the axis itself (d.x = d.z = 0), where u = ½ by definition.
//  - Spherical, about the centre, polar angle θ from +y:
//      u = atan2(d.x, d.z)/2π + ½,  θ = atan2(√(d.x² + d.z²), d.y),  v = 1 − θ/π.
//    Same u and seam as cylindrical. Poles: at +y (v = 1) and −y (v = 0) every u meets; there
//    u = ½. The centre itself gives (½, 1).
//  - Box (tri-planar selection, not blending): the dominant axis of |n| picks the face (ties:
//    x before y before z; a zero normal picks +x), the position projects onto the other two:
//      ±x: u = (n.x ≥ 0 ? 1 − q.z : q.z), v = q.y
//      ±y: u = q.x, v = (n.y ≥ 0 ? 1 − q.z : q.z)       (+y is the planar map)
//      ±z: u = (n.z ≥ 0 ? q.x : 1 − q.x), v = q.y
//    Every face shows the whole texture over the bounds. Seams: where the dominant axis changes
//    (45° on a sphere, the edges of a cube), uv is discontinuous.
//
// Seams and derivatives: across the cylindrical/spherical seam the quad's ∂u jumps by ≈ ±1, which
// trilinear filtering reads as extreme minification (a line of the coarsest level). With Repeat,
// pass seamDerivative(raster::ddx(u)) instead: it takes a jump beyond ½ as the seam.
//
// Never NaN or inf for finite p and any n (zero, denormal): atan2(0, 0) is defined as 0, and
// every division has a guarded denominator. atan2 is a polynomial (fastAtan2, max error 1e-5 rad,
// so u within 2e-6 of the exact value); the scalar references below use std::atan2 and are the
// test oracle.
// Selection: Material::mapping (scene files); lane vectors are shading's Vec3T (illumination.h).
// Cost: planar 2 FMAs, box ~12 operations, cylindrical/spherical one or two fastAtan2 (~15
// operations each) and a sqrt.
#pragma once

#include <cmath>

#include "math/bounds.h"
#include "scene/material.h"
#include "shading/illumination.h"
#include "shading/texture_sampler.h"

namespace lucerna::shading {

namespace mapping_detail {

// The bounds as the formulas use them: lo, centre, 1/extent and 2/extent (0 on flat axes).
struct MappingBounds {
    Vec3f lo, centre, invExtent, twoOverExtent;
};

inline MappingBounds mappingBounds(const Bounds3f& bounds) {
    const Bounds3f b = bounds.empty() ? Bounds3f{Vec3f(-1.0f), Vec3f(1.0f)} : bounds;
    const Vec3f e = b.extent();
    MappingBounds f;
    f.lo = b.lo;
    f.centre = b.center();
    for (int i = 0; i < 3; ++i) {
        f.invExtent[i] = e[i] > 1e-30f ? 1.0f / e[i] : 0.0f;
        f.twoOverExtent[i] = 2.0f * f.invExtent[i];
    }
    return f;
}

template <class F>
Vec3T<F> normalised(const Vec3T<F>& p, const MappingBounds& f) {  // q ∈ [0, 1]³ inside the bounds
    return {(p.x - F(f.lo.x)) * F(f.invExtent.x), (p.y - F(f.lo.y)) * F(f.invExtent.y),
            (p.z - F(f.lo.z)) * F(f.invExtent.z)};
}
template <class F>
Vec3T<F> centred(const Vec3T<F>& p, const MappingBounds& f) {  // d ∈ [−1, 1]³ inside the bounds
    return {(p.x - F(f.centre.x)) * F(f.twoOverExtent.x),
            (p.y - F(f.centre.y)) * F(f.twoOverExtent.y),
            (p.z - F(f.centre.z)) * F(f.twoOverExtent.z)};
}

template <class F>
F abs(F x) {
    return simd::select(x < F(0.0f), -x, x);
}

constexpr float kInvTwoPi = 0.159154943091895336f;
constexpr float kInvPi = 0.318309886183790672f;

}  // namespace mapping_detail

// atan2(y, x) ∈ [−π, π] for finite y, x; atan2(0, 0) = 0 (also for −0). Minimax odd polynomial
// of degree 11 for atan on [0, 1] (Abramowitz–Stegun 4.4.49 style), max error 1e-5 rad.
template <class F>
F fastAtan2(F y, F x) {
    using mapping_detail::abs;
    const F ax = abs(x), ay = abs(y);
    const F hi = simd::max(ax, ay), lo = simd::min(ax, ay);
    const F a = lo / simd::select(hi > F(0.0f), hi, F(1.0f));  // [0, 1]
    const F s = a * a;
    F r = F(-0.0117212f);
    r = r * s + F(0.05265332f);
    r = r * s + F(-0.11643287f);
    r = r * s + F(0.19354346f);
    r = r * s + F(-0.33262347f);
    r = r * s + F(0.99997726f);
    r = r * a;
    r = simd::select(ay > ax, F(1.57079632679f) - r, r);
    r = simd::select(x < F(0.0f), F(3.14159265359f) - r, r);
    return simd::select(y < F(0.0f), -r, r);
}

// A derivative of a Repeat-wrapped coordinate taken across a seam: d − round(d) ∈ [−½, ½].
template <class F>
F seamDerivative(F d) {
    return d - simd::nearbyint(d);
}

template <class F>
UvT<F> planarMapping(const Vec3T<F>& p, [[maybe_unused]] const Vec3T<F>& n,
                     const Bounds3f& bounds) {
    const Vec3T<F> q = mapping_detail::normalised(p, mapping_detail::mappingBounds(bounds));
    return {q.x, F(1.0f) - q.z};
}

template <class F>
UvT<F> cylindricalMapping(const Vec3T<F>& p, [[maybe_unused]] const Vec3T<F>& n,
                          const Bounds3f& bounds) {
    const mapping_detail::MappingBounds f = mapping_detail::mappingBounds(bounds);
    const Vec3T<F> d = mapping_detail::centred(p, f);
    const Vec3T<F> q = mapping_detail::normalised(p, f);
    return {fastAtan2(d.x, d.z) * F(mapping_detail::kInvTwoPi) + F(0.5f), q.y};
}

template <class F>
UvT<F> sphericalMapping(const Vec3T<F>& p, [[maybe_unused]] const Vec3T<F>& n,
                        const Bounds3f& bounds) {
    const Vec3T<F> d = mapping_detail::centred(p, mapping_detail::mappingBounds(bounds));
    const F theta = fastAtan2(simd::sqrt(d.x * d.x + d.z * d.z), d.y);  // [0, π]
    return {fastAtan2(d.x, d.z) * F(mapping_detail::kInvTwoPi) + F(0.5f),
            F(1.0f) - theta * F(mapping_detail::kInvPi)};
}

template <class F>
UvT<F> boxMapping(const Vec3T<F>& p, const Vec3T<F>& n, const Bounds3f& bounds) {
    using mapping_detail::abs;
    const Vec3T<F> q = mapping_detail::normalised(p, mapping_detail::mappingBounds(bounds));
    const F ax = abs(n.x), ay = abs(n.y), az = abs(n.z);
    const auto useX = (ax >= ay) && (ax >= az);
    const auto useY = !useX && (ay >= az);
    const F one(1.0f), zero(0.0f);
    // Face z by default, then overwritten by y and x where they dominate.
    F u = simd::select(n.z >= zero, q.x, one - q.x);
    F v = q.y;
    u = simd::select(useY, q.x, u);
    v = simd::select(useY, simd::select(n.y >= zero, one - q.z, q.z), v);
    u = simd::select(useX, simd::select(n.x >= zero, one - q.z, q.z), u);
    v = simd::select(useX, q.y, v);
    return {u, v};
}

// The mapping a material names; TextureMapping::Uv returns (0, 0): the caller uses mesh UVs.
template <class F>
UvT<F> mapUv(TextureMapping mapping, const Vec3T<F>& p, const Vec3T<F>& n, const Bounds3f& bounds) {
    switch (mapping) {
        case TextureMapping::Uv:
            break;
        case TextureMapping::Planar:
            return planarMapping(p, n, bounds);
        case TextureMapping::Cylindrical:
            return cylindricalMapping(p, n, bounds);
        case TextureMapping::Spherical:
            return sphericalMapping(p, n, bounds);
        case TextureMapping::Box:
            return boxMapping(p, n, bounds);
    }
    return {F(0.0f), F(0.0f)};
}

// Scalar reference of the angular maps with std::atan2 (the test oracle).
inline UvT<float> referenceAngularMapping(TextureMapping mapping, Vec3f p, const Bounds3f& bounds) {
    const mapping_detail::MappingBounds f = mapping_detail::mappingBounds(bounds);
    const double dx = (p.x - f.centre.x) * f.twoOverExtent.x;
    const double dy = (p.y - f.centre.y) * f.twoOverExtent.y;
    const double dz = (p.z - f.centre.z) * f.twoOverExtent.z;
    const double u = std::atan2(dx, dz) / (2.0 * 3.14159265358979323846) + 0.5;
    if (mapping == TextureMapping::Cylindrical) return {float(u), (p.y - f.lo.y) * f.invExtent.y};
    const double theta = std::atan2(std::sqrt(dx * dx + dz * dz), dy);
    return {float(u), float(1.0 - theta / 3.14159265358979323846)};
}

}  // namespace lucerna::shading
