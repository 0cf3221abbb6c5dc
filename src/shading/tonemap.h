// Exposure and tone mapping (DESIGN §4 output): maps linear scene RGB ∈ [0, ∞) to linear
// display RGB ∈ [0, 1], after shading and fog and before the output encoding (sRGB or linear,
// core/image.h encode8). Every operator works per channel and is generic in the lane type.
//
// Exposure is given in EV stops (photographic exposure value relative to the scene): the
// multiplier is 2^stops, so 0 leaves the image unchanged, +1 doubles and −1 halves it.
// exposureScale() converts once per frame; the kernels take the multiplier. Stops are clamped to
// [−64, 64] (a NaN setting counts as 0), so the multiplier is finite and positive.
//
// Operators (CLI `--tonemap clamp|reinhard|aces`, `--exposure STOPS`):
//   clamp     saturate x to [0, 1]: classic OpenGL output; highlights clip.
//   reinhard  x / (1 + x) per channel (Reinhard, Stark, Shirley, Ferwerda, "Photographic Tone
//             Reproduction for Digital Images", SIGGRAPH 2002, eq. 3, which applies it to
//             luminance). Per channel, not luminance: simple and never above 1 in any channel,
//             but bright saturated colours desaturate towards white and hue shifts slightly;
//             1 → 0.5, never reaches 1.
//   aces      K. Narkowicz's fit of the ACES RRT+ODT curve, "ACES Filmic Tone Mapping Curve"
//             (knarkowicz.wordpress.com, 2016-01-06): x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14),
//             saturated. 0 → 0, 1 → 0.8038, reaches 1 at x ≈ 7.24; monotonic on [0, ∞).
//             Used here without the 0.6 pre-exposure some ports bake in (use −0.737 stops for
//             that look). Like reinhard it is applied per channel, so hues shift in highlights.
//
// Robustness: inputs are taken as max(x, 0) with NaN → 0 and clamped to kToneMapMax = 1e18
// (∞ included) before the curves, so every output is finite and in [0, 1].
// Cost per lane: clamp 2 ops, reinhard ~4 and a division, aces ~8 and a division.
#pragma once

#include <cmath>
#include <string>
#include <utility>

#include "core/error.h"
#include "math/vec.h"
#include "scene/render_settings.h"
#include "shading/fast_math.h"
#include "simd/simd.h"

namespace lucerna::shading {

using lucerna::ToneMap;  // scene/render_settings.h

inline constexpr float kToneMapMax = 1e18f;  // x² still finite, every curve already at 1 here
inline constexpr float kMaxExposureStops = 64.0f;

// The multiplier for `stops` EV: 2^stops with stops clamped to [−64, 64]; NaN → 1.
inline float exposureScale(float stops) {
    if (!(stops == stops)) return 1.0f;
    const float s = stops < -kMaxExposureStops  ? -kMaxExposureStops
                    : stops > kMaxExposureStops ? kMaxExposureStops
                                                : stops;
    return std::exp2(s);
}

// [0, kToneMapMax] with NaN → 0: the domain every operator works on.
template <class F>
F sanitizeRadiance(const F& x) {
    return simd::select(x > F(0.0f), simd::min(x, F(kToneMapMax)), F(0.0f));
}

// clamp: x saturated to [0, 1].
template <class F>
F saturate(const F& x) {
    return simd::min(sanitizeRadiance(x), F(1.0f));
}

// reinhard: x / (1 + x) per channel.
template <class F>
F reinhard(const F& x) {
    const F c = sanitizeRadiance(x);
    return c / (F(1.0f) + c);
}

// aces: Narkowicz's fitted curve, saturated.
template <class F>
F aces(const F& x) {
    const F c = sanitizeRadiance(x);
    const F num = c * (F(2.51f) * c + F(0.03f));
    const F den = c * (F(2.43f) * c + F(0.59f)) + F(0.14f);
    return simd::min(num / den, F(1.0f));
}

// One channel: operator(x · exposure), exposure the multiplier from exposureScale. The operator
// is uniform across lanes (one switch per call).
template <class F>
F toneMap(ToneMap op, const F& x, const F& exposure) {
    const F e = x * exposure;
    switch (op) {
        case ToneMap::Clamp:
            return saturate(e);
        case ToneMap::Reinhard:
            return reinhard(e);
        case ToneMap::Aces:
            return aces(e);
    }
    return saturate(e);
}

// An RGB colour, per channel (the scalar edge: one pixel, one Color3f).
inline Color3f toneMap(ToneMap op, Color3f c, float exposure) {
    return {toneMap(op, c.x, exposure), toneMap(op, c.y, exposure), toneMap(op, c.z, exposure)};
}

// The resolve of a tile's colour planes (Framebuffer::TileFilter): dst[c] = the curve of
// src[c] · exposure for the colour planes c < 3, alpha (c = 3) as it is; `count` a multiple of
// the lane count. The image contract: a value that is not finite becomes 0 and is counted (the
// return value). The curves sanitise their input, so in practice only alpha can hold one.
// The values are stored as they come, with (y − y) summed on the side: 0 for finite y, NaN
// otherwise, so the sum says whether the planes hold any; only then are they filtered again
// with the counting (its masks are bitsets with AVX2: a conversion per pack, a third of the
// resolve's time when done for every pack).
template <ToneMap Op>
LUCERNA_FLATTEN size_t toneMapPlanes(const float* const src[4], float* const dst[4], int count,
                                     float exposure) {
    using simd::FloatL;
    const FloatL e(exposure);
    FloatL poison(0.0f);
    for (int i = 0; i < count; i += simd::kLanes)
        for (int c = 0; c < 4; ++c) {
            const FloatL x = simd::load(src[c] + i);
            const FloatL y = c < 3 ? toneMap(Op, x, e) : x;
            poison += y - y;
            simd::store(y, dst[c] + i);
        }
    if (simd::all(poison == poison)) return 0;
    size_t bad = 0;
    for (int i = 0; i < count; i += simd::kLanes)
        for (int c = 0; c < 4; ++c) {
            FloatL y = simd::load(dst[c] + i);
            const simd::MaskL nonFinite = !(simd::abs(y) <= FloatL(3.4028235e38f));
            bad += size_t(simd::popcount(nonFinite));
            y = simd::select(nonFinite, FloatL(0.0f), y);
            simd::store(y, dst[c] + i);
        }
    return bad;
}
inline size_t toneMapPlanes(ToneMap op, const float* const src[4], float* const dst[4], int count,
                            float exposure) {
    switch (op) {
        case ToneMap::Clamp:
            return toneMapPlanes<ToneMap::Clamp>(src, dst, count, exposure);
        case ToneMap::Reinhard:
            return toneMapPlanes<ToneMap::Reinhard>(src, dst, count, exposure);
        case ToneMap::Aces:
            return toneMapPlanes<ToneMap::Aces>(src, dst, count, exposure);
    }
    return toneMapPlanes<ToneMap::Clamp>(src, dst, count, exposure);
}

}  // namespace lucerna::shading
