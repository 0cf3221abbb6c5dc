// Texture sampling: a mip chain built once per texture, and nearest, bilinear
// and trilinear (mipmapped) filtering with Repeat and Clamp-to-edge wrapping, written once,
// generic in the lane type F (float or simd::FloatL, STYLE principle 5).
//
// Source: OpenGL 4.6 core specification §8.14 (texture minification: the scale factor ρ and
// λ = log2 ρ, §8.14.1 eq. 8.7/8.9; LINEAR and LINEAR_MIPMAP_LINEAR filtering, §8.14.2), §8.17
// (mipmap generation: a 2×2 box filter, sizes ⌊w/2⌋ × ⌊h/2⌋ down to 1×1).
//
// Conventions
//  - UV origin at the lower left, v up (OpenGL). Image row 0 is the top (DESIGN §4), so the
//    constructor stores every level bottom row first: texel (s, t) of a level is column s from
//    the left and row t from the BOTTOM. That flip is the only one, and happens once, in
//    MipTexture's constructor; all sampling code works in OpenGL texel space.
//  - Texel (s, t) of a w×h level has its centre at uv = ((s + ½)/w, (t + ½)/h).
//  - Repeat: uv → uv − ⌊uv⌋, correct for negative uv; the two taps of a bilinear fetch wrap
//    independently (texel −1 is texel w−1). Clamp: GL_CLAMP_TO_EDGE, uv clamped to [0, 1] and
//    taps clamped to [0, w−1], so the border texel's colour extends beyond the edge.
//  - Level of detail (trilinear), per lane, from the uv derivatives of the 2×2 quad (the
//    renderer passes raster::ddx(u), raster::ddx(v), raster::ddy(u), raster::ddy(v)):
//      ρ = max(|(∂u/∂x·w₀, ∂v/∂x·h₀)|, |(∂u/∂y·w₀, ∂v/∂y·h₀)|),  λ = log2 ρ,
//    clamped to [0, levels − 1] (λ ≤ 0 is magnification: bilinear on level 0), then the two
//    nearest levels ⌊λ⌋ and ⌊λ⌋ + 1 are sampled bilinearly and blended by λ − ⌊λ⌋. Non-finite
//    derivatives select the coarsest level. λ uses fastLog2 (absolute error ≤ 3e-7).
//  - TextureSlot: uv' = uv · scale + offset; the derivatives scale by `scale` (sampleSlot).
//
// Mip chain: level k+1 is ⌊w_k/2⌋ × ⌊h_k/2⌋ (at least 1), each axis filtered separately by the
// exact box filter of the footprint: even sizes take 2 taps (½, ½); an odd size n = 2m + 1
// takes 3 taps with weights ((m − i)/n, m/n, (i + 1)/n) for output texel i (the polyphase box
// of "Non-Power-of-Two Mipmapping", NVIDIA 2005): every input texel contributes exactly its
// area, so every level has the same mean as level 0 (no drift, no shift towards one edge); a
// size-1 axis is copied. Filtering happens in linear RGB, on level 0's decoded values.
//
// Memory: the float levels are RGBA float per texel, 16 bytes, in one 64-byte-aligned array;
// every level is float for float images (HDR, PFM, EXR, 16-bit): 4/3 of level 0 for square
// textures, at most 2× for 1×N (a 1024² texture: 16 MiB + 5.3 MiB). An 8-bit image keeps level 0
// as its 8-bit texels (4 bytes, shared with the scene's TexelImage, decoded through a 256-entry
// table per fetch) and only levels 1 … as float: a 1024² texture takes 4 MiB + 5.3 MiB in all,
// a quarter of the 16 + 21.3 MiB of a float image in the scene and an all-float chain.
// The lower levels stay float because they are averages of decoded linear values, which 8
// bits cannot hold exactly. AoS is chosen because every fetch is a per-lane gather: one texel
// address serves all four channels.
//
// Precision: the lane instances (float and FloatL) run identical operations and agree within
// 1e-5 (the compiler may contract u·w − ½ into an FMA in one and not the other); against the
// double-precision references below (the test oracle) they agree within 2e-5 absolute per channel
// for colours in [0, 1], |uv| ≤ 3 and sizes ≤ 64 (measured 1.6e-6, tests/texture_test.cpp); the
// error grows with |uv|·size, an ulp of the texel coordinate. Never NaN for finite texels: NaN or
// infinite uv sample a valid texel.
//
// Selection: the wrap mode per map (TextureSlot::wrap, scene files); the filter is a render
// setting (RenderSettings::textureFilter, CLI `--texture-filter nearest|bilinear|trilinear`).
//
// Cost per lane: nearest 1 gather, bilinear 4, trilinear 8 (4 where every lane of the pack has
// λ − ⌊λ⌋ = 0, e.g. under magnification). Gathers are scalar loads per lane (no intrinsics).
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/aligned.h"
#include "core/image.h"
#include "scene/material.h"
#include "scene/render_settings.h"
#include "scene/texture.h"
#include "shading/fast_math.h"
#include "simd/simd.h"

namespace lucerna::shading {

// A colour of lanes (linear RGBA).
template <class F>
struct RgbaT {
    F r, g, b, a;
};

// Texture coordinates of lanes.
template <class F>
struct UvT {
    F u, v;
};

using lucerna::TextureFilter;  // scene/render_settings.h: Nearest, Bilinear, Trilinear

namespace texture_detail {

template <class F>
using Int = simd::Int<F>;

inline int32_t selectInt(bool m, int32_t a, int32_t b) {
    return m ? a : b;
}
inline simd::IntL selectInt(const simd::IntMaskL& m, const simd::IntL& a, const simd::IntL& b) {
    return simd::select(m, a, b);
}
inline int32_t minInt(int32_t a, int32_t b) {
    return a < b ? a : b;
}
inline int32_t maxInt(int32_t a, int32_t b) {
    return a > b ? a : b;
}
inline simd::IntL minInt(const simd::IntL& a, const simd::IntL& b) {
    return simd::min(a, b);
}
inline simd::IntL maxInt(const simd::IntL& a, const simd::IntL& b) {
    return simd::max(a, b);
}

// ⌊x⌋, exact for every finite float; NaN and ±inf come back unchanged. (Not named `floor`:
// argument-dependent lookup would pick std::experimental::floor for the lanes, whose GCC 12
// AVX-512 path trips -Wmaybe-uninitialized inside the compiler's own header.)
template <class F>
F floorOf(F x) {
    const auto small = simd::max(x, -x) < F(8388608.0f);  // |x| < 2^23; false for NaN, inf
    const F xs = simd::select(small, x, F(0.0f));
    const F t = simd::toFloat(simd::toInt(xs));  // truncation towards zero
    const F down = simd::select(t > xs, t - F(1.0f), t);
    return simd::select(small, down, x);  // |x| ≥ 2^23 is already an integer
}

template <class F>
RgbaT<F> lerp(const RgbaT<F>& a, const RgbaT<F>& b, const F& t) {
    const F s = F(1.0f) - t;  // a·(1−t) + b·t: exactly a at t = 0 and exactly b at t = 1
    return {a.r * s + b.r * t, a.g * s + b.g * t, a.b * s + b.b * t, a.a * s + b.a * t};
}

// One level of the chain: its size and where its texels start in the texel array.
struct LevelInfo {
    int32_t width = 1, height = 1, offset = 0;
    float widthF = 1, heightF = 1;
};

// A level's size per lane (the level index may differ between lanes under trilinear).
template <class F>
struct LevelLanes {
    Int<F> width, height, offset;
    F widthF, heightF;
};

template <class F>
LevelLanes<F> broadcast(const LevelInfo& l) {
    return {Int<F>(l.width), Int<F>(l.height), Int<F>(l.offset), F(l.widthF), F(l.heightF)};
}
inline LevelLanes<float> levelLanes(const LevelInfo* levels, int32_t level) {
    return broadcast<float>(levels[level]);
}
inline LevelLanes<simd::FloatL> levelLanes(const LevelInfo* levels, const simd::IntL& level) {
    using simd::FloatL;
    using simd::IntL;
    return {IntL([&](auto i) { return levels[level[i]].width; }),
            IntL([&](auto i) { return levels[level[i]].height; }),
            IntL([&](auto i) { return levels[level[i]].offset; }),
            FloatL([&](auto i) { return levels[level[i]].widthF; }),
            FloatL([&](auto i) { return levels[level[i]].heightF; })};
}

// Where a chain's texels live: indices below `count8` are 8-bit RGBA texels of level 0
// (decoded through the colour and alpha tables of decodeTable8), the rest are float texels at
// floats[index − count8]. A float texture has count8 = 0.
struct TexelSource {
    const uint8_t* rgba8 = nullptr;
    int32_t count8 = 0;
    const float* colour = nullptr;
    const float* alpha = nullptr;
    const Vec4f* floats = nullptr;
};

inline Vec4f fetch(const TexelSource& source, int32_t index) {
    if (index < source.count8) {
        const uint8_t* p = source.rgba8 + 4 * size_t(index);
        return {source.colour[p[0]], source.colour[p[1]], source.colour[p[2]], source.alpha[p[3]]};
    }
    return source.floats[index - source.count8];
}

// The texel at `index` of the chain, per lane.
inline RgbaT<float> gather(const TexelSource& source, int32_t index) {
    const Vec4f t = fetch(source, index);
    return {t.x, t.y, t.z, t.w};
}
inline RgbaT<simd::FloatL> gather(const TexelSource& source, const simd::IntL& index) {
    alignas(64) float r[simd::kLanes], g[simd::kLanes], b[simd::kLanes], a[simd::kLanes];
    for (int i = 0; i < simd::kLanes; ++i) {
        const Vec4f t = fetch(source, index[i]);
        r[i] = t.x;
        g[i] = t.y;
        b[i] = t.z;
        a[i] = t.w;
    }
    return {simd::load(r), simd::load(g), simd::load(b), simd::load(a)};
}

// uv − ⌊uv⌋ in [0, 1] (1 only by rounding, which wraps correctly); NaN and inf give 0.
template <class F>
F repeatCoordinate(F u) {
    const F f = u - floorOf(u);
    return simd::select((f >= F(0.0f)) && (f <= F(1.0f)), f, F(0.0f));
}
// uv clamped to [0, 1]; NaN gives 0.
template <class F>
F clampCoordinate(F u) {
    const F c = simd::select(u > F(0.0f), u, F(0.0f));
    return simd::select(c < F(1.0f), c, F(1.0f));
}

// The texel index along one axis of size n for nearest filtering.
template <class F>
Int<F> nearestTap(F u, const Int<F>& n, const F& nf, TextureWrap wrap) {
    using I = Int<F>;
    if (wrap == TextureWrap::Repeat) {
        const I i = simd::toInt(floorOf(repeatCoordinate(u) * nf));  // [0, n]
        return selectInt(i >= n, i - n, i);
    }
    return minInt(simd::toInt(floorOf(clampCoordinate(u) * nf)), n - I(1));
}

// The two texel indices along one axis of size n for linear filtering, and the weight of i1.
template <class F>
struct LinearTaps {
    Int<F> i0, i1;
    F frac;
};
template <class F>
LinearTaps<F> linearTaps(F u, const Int<F>& n, const F& nf, TextureWrap wrap) {
    using I = Int<F>;
    const bool repeat = wrap == TextureWrap::Repeat;
    const F s = (repeat ? repeatCoordinate(u) : clampCoordinate(u)) * nf - F(0.5f);
    const F s0 = floorOf(s);  // [−1, n − 1]
    I i0 = simd::toInt(s0);
    I i1 = i0 + I(1);
    if (repeat) {
        i0 = selectInt(i0 < I(0), i0 + n, i0);
        i1 = selectInt(i1 >= n, i1 - n, i1);
    } else {
        i0 = maxInt(i0, I(0));
        i1 = minInt(i1, n - I(1));
    }
    return {i0, i1, s - s0};
}

template <class F>
RgbaT<F> bilinear(const LevelLanes<F>& level, const TexelSource& texels, F u, F v,
                  TextureWrap wrap) {
    const LinearTaps<F> x = linearTaps(u, level.width, level.widthF, wrap);
    const LinearTaps<F> y = linearTaps(v, level.height, level.heightF, wrap);
    const Int<F> row0 = level.offset + y.i0 * level.width;
    const Int<F> row1 = level.offset + y.i1 * level.width;
    const RgbaT<F> bottom = lerp(gather(texels, row0 + x.i0), gather(texels, row0 + x.i1), x.frac);
    const RgbaT<F> top = lerp(gather(texels, row1 + x.i0), gather(texels, row1 + x.i1), x.frac);
    return lerp(bottom, top, y.frac);
}

}  // namespace texture_detail

// A texture with its full mip chain, immutable after construction (safe to share between
// threads). Built once per scene texture.
class MipTexture {
public:
    // A 1×1 opaque white texture (the identity of the multiplicative maps).
    MipTexture();
    // Builds the chain; an empty image gives the 1×1 white texture. Throws lucerna::Error when
    // the chain would exceed 2^31 texels.
    explicit MipTexture(const Image& image);
    // 8-bit texels stay 8-bit at level 0 (shared with `image`, not copied) and are decoded at
    // sampling; the further levels are float, filtered from the decoded level 0 exactly as
    // from a float image, so every sample equals the float chain's bit for bit.
    explicit MipTexture(const TexelImage& image);
    explicit MipTexture(const Texture& texture) : MipTexture(texture.image) {}

    int levels() const { return int(levels_.size()); }
    int width(int level) const { return levels_[size_t(level)].width; }
    int height(int level) const { return levels_[size_t(level)].height; }
    // Texel (s, t) of `level` in OpenGL texel space: t counts rows from the BOTTOM.
    Vec4f texel(int level, int s, int t) const {
        const texture_detail::LevelInfo& l = levels_[size_t(level)];
        return texture_detail::fetch(source_, l.offset + t * l.width + s);
    }
    // Bytes of the chain's own texels (an 8-bit level 0 is shared with the scene's texture).
    size_t bytes() const { return texels_.size() * sizeof(Vec4f); }
    // Bytes the chain of a width × height image allocates: every level as float, or levels
    // 1 … only when `eightBit` (then level 0 is the scene texture's 8-bit texels, shared).
    static size_t chainBytes(int width, int height, bool eightBit);

    // The texel containing uv on `level` (clamped to [0, levels − 1]).
    template <class F>
    RgbaT<F> sampleNearest(int level, F u, F v, TextureWrap wrap) const {
        const texture_detail::LevelInfo& l = levels_[size_t(clampLevel(level))];
        const texture_detail::LevelLanes<F> ll = texture_detail::broadcast<F>(l);
        const auto s = texture_detail::nearestTap(u, ll.width, ll.widthF, wrap);
        const auto t = texture_detail::nearestTap(v, ll.height, ll.heightF, wrap);
        return texture_detail::gather(source_, ll.offset + t * ll.width + s);
    }

    // Bilinear interpolation of the four texels around uv on `level` (clamped).
    template <class F>
    RgbaT<F> sampleBilinear(int level, F u, F v, TextureWrap wrap) const {
        const texture_detail::LevelInfo& l = levels_[size_t(clampLevel(level))];
        return texture_detail::bilinear(texture_detail::broadcast<F>(l), source_, u, v, wrap);
    }

    // λ ∈ [0, levels − 1] from the uv derivatives (see the top of the file).
    template <class F>
    F lod(F dudx, F dvdx, F dudy, F dvdy) const {
        const F w(levels_[0].widthF), h(levels_[0].heightF);
        const F ax = dudx * w, ay = dvdx * h, bx = dudy * w, by = dvdy * h;
        F rho2 = simd::max(ax * ax + ay * ay, bx * bx + by * by);
        rho2 = simd::select(rho2 < F(1e30f), rho2, F(1e30f));  // inf, NaN: coarsest level
        rho2 = simd::select(rho2 > F(1.0f), rho2, F(1.0f));    // magnification: λ = 0
        const F lambda = F(0.5f) * fastLog2(rho2);             // log2 ρ = ½ log2 ρ²
        return simd::min(simd::max(lambda, F(0.0f)), F(float(levels() - 1)));
    }

    // Trilinear (LINEAR_MIPMAP_LINEAR) sample with the LOD from the uv derivatives.
    template <class F>
    RgbaT<F> sampleTrilinear(F u, F v, F dudx, F dvdx, F dudy, F dvdy, TextureWrap wrap) const {
        using I = texture_detail::Int<F>;
        const F lambda = lod(dudx, dvdx, dudy, dvdy);
        const I l0 = simd::toInt(lambda);  // λ ≥ 0: truncation is ⌊λ⌋
        const F t = lambda - simd::toFloat(l0);
        const RgbaT<F> c0 = texture_detail::bilinear(texture_detail::levelLanes(levels_.data(), l0),
                                                     source_, u, v, wrap);
        if (!simd::any(t > F(0.0f))) return c0;
        const I l1 = texture_detail::minInt(l0 + I(1), I(levels() - 1));
        const RgbaT<F> c1 = texture_detail::bilinear(texture_detail::levelLanes(levels_.data(), l1),
                                                     source_, u, v, wrap);
        return texture_detail::lerp(c0, c1, t);
    }

    // Dispatch on the filter; Nearest and Bilinear read level 0 and ignore the derivatives.
    template <class F>
    RgbaT<F> sample(TextureFilter filter, F u, F v, F dudx, F dvdx, F dudy, F dvdy,
                    TextureWrap wrap) const {
        switch (filter) {
            case TextureFilter::Nearest:
                return sampleNearest(0, u, v, wrap);
            case TextureFilter::Bilinear:
                return sampleBilinear(0, u, v, wrap);
            case TextureFilter::Trilinear:
                break;
        }
        return sampleTrilinear(u, v, dudx, dvdx, dudy, dvdy, wrap);
    }

private:
    int clampLevel(int level) const { return level < 0 ? 0 : std::min(level, levels() - 1); }

    // Sizes and offsets; sets levels_ and returns the texels of the whole chain.
    int64_t layoutLevels(int width, int height);
    // Fills levels 1 … from level 0 (source_ set up) by the separable box filter, in double.
    void filterLevels();

    std::vector<texture_detail::LevelInfo> levels_;
    std::shared_ptr<const uint8_t> rgba8_;  // level 0 when the source is 8-bit
    AlignedVector<Vec4f> texels_;           // the float levels, bottom row first, row-major
    texture_detail::TexelSource source_;    // reads either (copying a MipTexture re-points it)

public:
    MipTexture(const MipTexture& other) { *this = other; }
    MipTexture& operator=(const MipTexture& other) {
        levels_ = other.levels_;
        rgba8_ = other.rgba8_;
        texels_ = other.texels_;
        source_ = other.source_;
        source_.floats = texels_.data();
        return *this;
    }
    MipTexture(MipTexture&&) noexcept = default;
    MipTexture& operator=(MipTexture&&) noexcept = default;
};

// uv' = uv · scale + offset (TextureSlot).
template <class F>
UvT<F> applySlot(const TextureSlot& slot, F u, F v) {
    return {u * F(slot.scale.x) + F(slot.offset.x), v * F(slot.scale.y) + F(slot.offset.y)};
}

// Samples `texture` as `slot` says: its uv transform (the derivatives scale with it) and wrap.
template <class F>
RgbaT<F> sampleSlot(const MipTexture& texture, const TextureSlot& slot, TextureFilter filter, F u,
                    F v, F dudx, F dvdx, F dudy, F dvdy) {
    const UvT<F> uv = applySlot(slot, u, v);
    const F su(slot.scale.x), sv(slot.scale.y);
    return texture.sample(filter, uv.u, uv.v, dudx * su, dvdx * sv, dudy * su, dvdy * sv,
                          slot.wrap);
}

// Scalar references, straight from the OpenGL specification §8.14 in double precision, without
// the lane code's tricks (no coordinate reduction, index wrapping by modulo): the test oracle.
Vec4f referenceNearest(const MipTexture& texture, int level, float u, float v, TextureWrap wrap);
Vec4f referenceBilinear(const MipTexture& texture, int level, float u, float v, TextureWrap wrap);
double referenceLod(const MipTexture& texture, float dudx, float dvdx, float dudy, float dvdy);
Vec4f referenceTrilinear(const MipTexture& texture, float u, float v, float dudx, float dvdx,
                         float dudy, float dvdy, TextureWrap wrap);

}  // namespace lucerna::shading
