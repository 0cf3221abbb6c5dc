// Raster stage of the sort-middle rasterizer (DESIGN §3, llvmpipe's lp_rast): every 64×64
// tile is rasterized by one thread, visiting its binned triangles in submission order. Per
// triangle the tile is walked hierarchically — 16×16 sub-tiles are rejected, accepted whole or
// split by their corner edge values — down to 4×4 blocks, where coverage (exact integer edge
// functions), depth, stencil and shading run on 16 SIMD lanes (four 2×2 quads).
//
// A pass is parameterised by a fragment program P, a plain struct:
//   static constexpr bool kShades;              // false: depth/stencil only, colour untouched
//   void shade(const Fragments&, ColorL&) const; // colour of the active lanes
// Depth and stencil are tested before shading (early z), so P is called only for blocks with
// at least one visible fragment. A program that runs the illumination kernel also defines
//   static constexpr bool kFlushDenormals = true;
// and the pass's workers then rasterize its tiles under simd::FlushDenormals (float_mode.h).
#pragma once

#include <algorithm>
#include <bit>
#include <concepts>
#include <optional>
#include <span>

#include "core/parallel.h"
#include "core/timer.h"
#include "raster/framebuffer.h"
#include "raster/geometry.h"
#include "raster/pass_state.h"
#include "simd/float_mode.h"

namespace lucerna::raster {

using simd::FloatL;
using simd::IntL;
using simd::MaskL;

struct ColorL {
    FloatL r, g, b, a;
};

// The lanes of one triangle in a packed call (PassState::packFragments).
struct TriangleRun {
    const TriangleSetup* triangle;
    MaskL lanes;
};

// The fragments of one triangle in one 4×4 block, as a fragment program sees them; or, in a
// packed call, the fragments of several triangles of one draw and facing in one block.
struct Fragments {
    const TriangleSetup* triangle = nullptr;  // packed: the first run's
    // Packed calls only: the lanes of each triangle, disjoint, together covering `active`.
    // Empty: every lane is `triangle`'s.
    std::span<const TriangleRun> runs;
    int x = 0, y = 0;  // pixel coordinates of the block's top-left pixel
    MaskL coverage;    // lanes inside the triangle and the viewport
    MaskL active;      // covered lanes that passed depth and stencil: those written
    FloatL depth;      // window depth in [0, 1]
    // Perspective-correct barycentrics over the draw's original triangle (clipping undone),
    // valid in every lane, also the helper lanes of partly covered quads (for derivatives).
    // Packed: each lane's over its own triangle; lanes outside `active` hold the first run's,
    // and quads may mix triangles, so ddx/ddy mean nothing there (a program that needs
    // derivatives does not accept packed calls).
    FloatL b0, b1, b2;
    bool frontFacing = true;
    // Pixel centre coordinates of the lanes.
    FloatL pixelX() const;
    FloatL pixelY() const;
};

// Screen-space derivatives of a quantity across each 2×2 quad (coarse, as GPUs compute them):
// the difference between the quad's right and left columns, and its bottom and top rows. Valid
// in every lane because the raster interpolates all 16 lanes, covered or not.
inline FloatL ddx(const FloatL& v) {
    return FloatL([&](auto i) { return v[(int(i) & ~3) | 1] - v[int(i) & ~3]; });
}
inline FloatL ddy(const FloatL& v) {
    return FloatL([&](auto i) { return v[(int(i) & ~3) | 2] - v[int(i) & ~3]; });
}

// A program may also define `bool packs(uint32_t drawId) const`: true when it shades the
// draw's fragments correctly from packed calls (Fragments::runs), as packed passes give them.
template <class P>
concept FragmentProgram = requires(const P& p, const Fragments& f, ColorL& c) {
    { P::kShades } -> std::convertible_to<bool>;
    p.shade(f, c);
};

template <class P>
bool packsDraw(const P& program, uint32_t drawId) {
    if constexpr (requires {
                      { program.packs(drawId) } -> std::convertible_to<bool>;
                  })
        return program.packs(drawId);
    return false;
}

// A program that writes nothing but depth and stencil.
struct DepthOnlyProgram {
    static constexpr bool kShades = false;
    void shade(const Fragments&, ColorL&) const {}
};

struct RasterStats {
    size_t trianglesIn = 0;
    size_t trianglesSetUp = 0;
    size_t fragments = 0;  // fragments that passed depth and stencil
    double setupMs = 0;    // geometry stage: clip, setup, bin
    double rasterMs = 0;   // raster stage: coverage, depth, shading
};

namespace detail {

inline const FloatL& laneXf() {
    static const FloatL v([](auto i) { return float(laneX(int(i))); });
    return v;
}
inline const FloatL& laneYf() {
    static const FloatL v([](auto i) { return float(laneY(int(i))); });
    return v;
}

// a `func` b per lane, for depth (float lanes) and stencil (int lanes) tests.
template <class V>
[[gnu::always_inline]] inline typename V::mask_type compare(CompareFunc func, const V& a,
                                                            const V& b) {
    using Mask = typename V::mask_type;
    switch (func) {
        case CompareFunc::Never:
            return Mask(false);
        case CompareFunc::Less:
            return a < b;
        case CompareFunc::LessEqual:
            return a <= b;
        case CompareFunc::Equal:
            return a == b;
        case CompareFunc::Greater:
            return a > b;
        case CompareFunc::GreaterEqual:
            return a >= b;
        case CompareFunc::NotEqual:
            return a != b;
        case CompareFunc::Always:
            return Mask(true);
    }
    return Mask(true);
}

inline IntL applyStencilOp(StencilOp op, const IntL& s, int ref) {
    switch (op) {
        case StencilOp::Keep:
            return s;
        case StencilOp::Zero:
            return IntL(0);
        case StencilOp::Replace:
            return IntL(ref);
        case StencilOp::IncrementWrap:
            return (s + 1) & 0xff;
        case StencilOp::DecrementWrap:
            return (s - 1) & 0xff;
        case StencilOp::IncrementClamp:
            return simd::min(s + 1, IntL(255));
        case StencilOp::DecrementClamp:
            return simd::max(s - 1, IntL(0));
        case StencilOp::Invert:
            return (~s) & 0xff;
    }
    return s;
}

// Depth/stencil test and write for one block; returns the lanes that pass both.
template <bool kStencil>
[[gnu::always_inline]] inline MaskL depthStencil(const PassState& st, bool frontFacing,
                                                 const MaskL& coverage, const FloatL& z,
                                                 float* depthBlock, uint8_t* stencilBlock) {
    FloatL d = simd::load(depthBlock);
    MaskL depthPass = coverage && compare(st.depthFunc, z, d);
    MaskL pass = depthPass;
    if constexpr (kStencil) {
        const StencilState& ss = st.stencil;
        IntL s([&](auto i) { return int32_t(stencilBlock[i]); });
        IntL ref(int(ss.ref & ss.readMask));
        MaskL stencilPass = coverage && simd::toMask(compare(ss.func, ref, s & int(ss.readMask)));
        const StencilFaceOps& ops = frontFacing ? ss.front : ss.back;
        IntL next = s;
        next = simd::select(simd::toIntMask(coverage && !stencilPass),
                            applyStencilOp(ops.stencilFail, s, ss.ref), next);
        next = simd::select(simd::toIntMask(stencilPass && !depthPass),
                            applyStencilOp(ops.depthFail, s, ss.ref), next);
        next = simd::select(simd::toIntMask(stencilPass && depthPass),
                            applyStencilOp(ops.pass, s, ss.ref), next);
        next = (s & ~int(ss.writeMask)) | (next & int(ss.writeMask));
        for (int i = 0; i < simd::kLanes; ++i) stencilBlock[i] = uint8_t(next[i]);
        pass = pass && stencilPass;
    }
    if (st.depthWrite) simd::store(simd::select(pass, z, d), depthBlock);
    return pass;
}

// The block of a pass that shades nothing and has no stencil (depth pre-passes, shadow maps),
// on native registers (FloatH) where the pack is several of them (AVX2, simd::kSplitKernels):
// GCC 12's fixed_size<16> keeps masks as bitsets there, and the generic block rebuilt a vector
// mask from bits for every select (a vmovmskps, a broadcast and a compare per half: a quarter
// of the pre-pass walk's time, perf). Same lanes, same depths.
inline constexpr bool kNativeDepthBlocks = simd::kSplitKernels;
struct NativeLanes {
    using FloatH = simd::FloatH;
    using IntH = simd::IntH;
    IntH step[3][simd::kParts];  // the edges' lane steps, per part
    FloatH zLane[simd::kParts];  // the depth plane's lane steps, per part
    NativeLanes(const IntL (&steps)[3], const FloatL& z) {
        for (int h = 0; h < simd::kParts; ++h) {
            for (int e = 0; e < 3; ++e) step[e][h] = simd::part(steps[e], h);
            zLane[h] = simd::part(z, h);
        }
    }
};
// Covered (edge values e, all lanes when `full`), depth-tested lanes of the block, written to
// depth (depthWrite) and, with `shown`, recorded as triangle `ref`; returns them as bits.
[[gnu::always_inline]] inline uint32_t depthOnlyBlock(const NativeLanes& l, CompareFunc func,
                                                      bool depthWrite, const int32_t (&e)[3],
                                                      bool full, float zBlock, float* depth,
                                                      int32_t* shown, int32_t ref) {
    using simd::FloatH, simd::IntH, simd::MaskH;
    constexpr int kPartLanes = int(FloatH::size());
    uint32_t bits = 0;
    for (int h = 0; h < simd::kParts; ++h) {
        MaskH pass(true);
        if (!full) {
            const IntH c = (IntH(e[0]) + l.step[0][h]) | (IntH(e[1]) + l.step[1][h]) |
                           (IntH(e[2]) + l.step[2][h]);
            pass = simd::toMask(c > IntH(-1));
        }
        float* d = depth + kPartLanes * h;
        const FloatH old = simd::load<FloatH>(d);
        const FloatH z = FloatH(zBlock) + l.zLane[h];
        pass = pass && compare(func, z, old);
        if (depthWrite) simd::store(simd::select(pass, z, old), d);
        if (shown) {
            int32_t* s = shown + kPartLanes * h;
            const IntH was = simd::load<IntH>(s);
            auto take = simd::toIntMask(pass);
            if (func == CompareFunc::Equal) take = take && was < IntH(0);  // ties: the first
            simd::store(simd::select(take, IntH(ref), was), s);
        }
        bits |= simd::bitsFromMask(pass) << (kPartLanes * h);
    }
    return bits;
}

[[gnu::always_inline]] inline void blendAndWrite(BlendMode blend, const MaskL& active,
                                                 const ColorL& src, float* r, float* g, float* b,
                                                 float* a) {
    float* planes[4] = {r, g, b, a};
    const FloatL* values[4] = {&src.r, &src.g, &src.b, &src.a};
    for (int c = 0; c < 4; ++c) {
        FloatL dst = simd::load(planes[c]);
        FloatL out = *values[c];
        switch (blend) {
            case BlendMode::None:
                break;
            case BlendMode::Alpha:
                out = *values[c] * src.a + dst * (1.0f - src.a);
                break;
            case BlendMode::Additive:
                out = dst + *values[c];
                break;
        }
        simd::store(simd::select(active, out, dst), planes[c]);
    }
}

// The first half of a packed pass (rasterizeTilePacked): a walk that shades nothing but
// records, per pixel, the triangle of the last fragment to pass; under depth test Equal, of the
// first (PassState::packFragments).
struct VisibilityRecorder {
    static constexpr bool kShades = false;
    static constexpr bool kRecords = true;
    int32_t* shown;  // the tile's pixels in block layout: a triangle reference, or −1
    int32_t ref;     // this triangle's: batch << 16 | index of its set-up in the batch
    void shade(const Fragments&, ColorL&) const {}
};
template <class P>
inline constexpr bool kRecords = requires {
    requires P::kRecords;
};
template <class P>
inline constexpr bool kFlushesDenormals = requires {
    requires P::kFlushDenormals;
};

// Per triangle, per tile: the values that are constant over the walk.
struct TriangleInTile {
    const TriangleSetup* t;
    const ClipBarycentrics* clip;  // nullptr when not clipped
    int32_t edgeAtOrigin[3];       // E at the tile's top-left pixel, clamped to ±2^30
    IntL laneStep[3];              // A·laneX + B·laneY
    FloatL zLane;                  // the depth plane's steps across the block's lanes
};

// Depth at the centre of pixel (ox, oy) of the triangle's plane; block (bx, by) of the tile
// adds its offset (blockCornerDepth) and the lanes' steps (blockDepth). Shared by the walk, its
// native depth-only block and packed shading, so all compute the same depths.
[[gnu::always_inline]] inline float depthAtOrigin(const TriangleSetup& t, int ox, int oy) {
    return t.z0 + t.zdx * (float(ox) + 0.5f - t.x0) + t.zdy * (float(oy) + 0.5f - t.y0);
}
[[gnu::always_inline]] inline float blockCornerDepth(float zOrigin, float zdx, float zdy, int bx,
                                                     int by) {
    return zOrigin + zdx * float(bx * kBlockSize) + zdy * float(by * kBlockSize);
}
[[gnu::always_inline]] inline FloatL blockDepth(float zOrigin, float zdx, float zdy,
                                                const FloatL& zLane, int bx, int by) {
    return blockCornerDepth(zOrigin, zdx, zdy, bx, by) + zLane;
}

// Perspective-correct barycentrics over the original triangle of the block whose top-left
// pixel is (px, py), in all 16 lanes. Out of line, so that shading as drawn and packed shading
// get the same bits (inlined, GCC contracts the sums into FMAs differently in each).
[[gnu::noinline]] LUCERNA_FLATTEN inline void blockBarycentrics(const TriangleSetup& t,
                                                                const ClipBarycentrics* clip,
                                                                int px, int py, Fragments& f) {
    if (clip) {
        // Clipped: the original triangle's homogeneous planes (ClipBarycentrics), at the block's
        // top-left pixel centre in double, then small lane steps in float.
        const ClipBarycentrics& h = *clip;
        const double cx = double(px) + 0.5, cy = double(py) + 0.5;
        FloatL u[3];
        for (int k = 0; k < 3; ++k)
            u[k] = float(h.a[k] * cx + h.b[k] * cy + h.c[k]) +
                   (float(h.a[k]) * laneXf() + float(h.b[k]) * laneYf());
        const FloatL inv = 1.0f / (u[0] + u[1] + u[2]);
        f.b0 = u[0] * inv;
        f.b1 = u[1] * inv;
        f.b2 = u[2] * inv;
    } else {
        // Perspective-correct barycentrics: interpolate λ_k/w_k linearly on screen, renormalise.
        float fx = float(px) + 0.5f - t.x0, fy = float(py) + 0.5f - t.y0;
        FloatL l1 = (t.l1dx * fx + t.l1dy * fy) + (t.l1dx * laneXf() + t.l1dy * laneYf());
        FloatL l2 = (t.l2dx * fx + t.l2dy * fy) + (t.l2dx * laneXf() + t.l2dy * laneYf());
        FloatL q0 = (1.0f - l1 - l2) * t.invW[0], q1 = l1 * t.invW[1], q2 = l2 * t.invW[2];
        FloatL inv = simd::reciprocalNewton(q0 + q1 + q2);
        FloatL b1 = q1 * inv, b2 = q2 * inv;
        f.b0 = 1.0f - b1 - b2;
        f.b1 = b1;
        f.b2 = b2;
    }
}

template <class P>
inline void shadeBlock(const TriangleInTile& tt, const PassState& st, const P& program, int px,
                       int py, const MaskL& coverage, const FloatL& z, const MaskL& active,
                       Framebuffer& fb, int tile, int offset) {
    const TriangleSetup& t = *tt.t;
    Fragments f;
    f.triangle = &t;
    f.x = px;
    f.y = py;
    f.coverage = coverage;
    f.active = active;
    f.depth = z;
    f.frontFacing = t.frontFacing != 0;
    blockBarycentrics(t, tt.clip, px, py, f);
    ColorL c;
    program.shade(f, c);
    if (st.colorWrite)
        blendAndWrite(st.blend, active, c, fb.color(tile, 0) + offset, fb.color(tile, 1) + offset,
                      fb.color(tile, 2) + offset, fb.color(tile, 3) + offset);
}

// Walks the 4×4 blocks [bx0, bx1] × [by0, by1] (tile block coordinates) of one triangle.
// `full`: the edges are known to be non-negative over the whole range. Everything the loop
// reads is copied to locals first: the stores to the buffers (the stencil's are char stores,
// which may alias anything) would otherwise force reloads on every block.
template <class P, bool kStencil>
inline size_t walkBlocks(const TriangleInTile& tt, const PassState& state, const P& program,
                         Framebuffer& fb, int tile, int ox, int oy, int bx0, int by0, int bx1,
                         int by1, bool full) {
    const PassState st = state;
    const TriangleSetup& t = *tt.t;
    const int32_t a0 = t.edgeA[0], a1 = t.edgeA[1], a2 = t.edgeA[2];
    const int32_t b0 = t.edgeB[0], b1 = t.edgeB[1], b2 = t.edgeB[2];
    const IntL step0 = tt.laneStep[0], step1 = tt.laneStep[1], step2 = tt.laneStep[2];
    const FloatL zLane = tt.zLane;
    const float zdx = t.zdx, zdy = t.zdy;
    const float zOrigin = depthAtOrigin(t, ox, oy);
    const bool frontFacing = t.frontFacing != 0;
    const int width = fb.width(), height = fb.height();
    float* depthTile = fb.depth(tile);
    uint8_t* stencilTile = fb.stencil(tile);
    size_t fragments = 0;
    constexpr bool kNative = kNativeDepthBlocks && !P::kShades && !kStencil;
    std::optional<NativeLanes> native;
    if constexpr (kNative) native.emplace(tt.laneStep, zLane);
    for (int by = by0; by <= by1; ++by) {
        const int py = oy + by * kBlockSize;
        int32_t e0 = tt.edgeAtOrigin[0] + b0 * (by * kBlockSize) + a0 * (bx0 * kBlockSize);
        int32_t e1 = tt.edgeAtOrigin[1] + b1 * (by * kBlockSize) + a1 * (bx0 * kBlockSize);
        int32_t e2 = tt.edgeAtOrigin[2] + b2 * (by * kBlockSize) + a2 * (bx0 * kBlockSize);
        const bool rowOutside = py + kBlockSize > height;
        for (int bx = bx0; bx <= bx1;
             ++bx, e0 += a0 * kBlockSize, e1 += a1 * kBlockSize, e2 += a2 * kBlockSize) {
            const int px = ox + bx * kBlockSize;
            if constexpr (kNative) {
                if (!rowOutside && px + kBlockSize <= width) {
                    const int offset = (by * kBlocksPerTileSide + bx) * simd::kLanes;
                    const float zBlock = blockCornerDepth(zOrigin, zdx, zdy, bx, by);
                    int32_t* shown = nullptr;
                    int32_t ref = 0;
                    if constexpr (kRecords<P>) shown = program.shown + offset, ref = program.ref;
                    fragments += size_t(std::popcount(
                        depthOnlyBlock(*native, st.depthFunc, st.depthWrite, {e0, e1, e2}, full,
                                       zBlock, depthTile + offset, shown, ref)));
                    continue;
                }
            }
            MaskL coverage(true);
            if (!full)
                coverage = simd::toMask(
                    ((IntL(e0) + step0) | (IntL(e1) + step1) | (IntL(e2) + step2)) >= 0);
            if (rowOutside || px + kBlockSize > width)
                coverage =
                    coverage && simd::toMask(laneXs() + px < width && laneYs() + py < height);
            // Depth-only passes run the block branch-free (a masked store of nothing is
            // free, a mispredicted branch is not); shading passes skip empty blocks early.
            if constexpr (P::kShades || kStencil)
                if (simd::none(coverage)) continue;

            const int offset = (by * kBlocksPerTileSide + bx) * simd::kLanes;
            const FloatL z = blockDepth(zOrigin, zdx, zdy, zLane, bx, by);
            const MaskL active = depthStencil<kStencil>(st, frontFacing, coverage, z,
                                                        depthTile + offset, stencilTile + offset);
            fragments += size_t(simd::popcount(active));
            if constexpr (kRecords<P>) {
                // Packed pass: the lanes now show this triangle.
                int32_t* shown = program.shown + offset;
                const IntL was = simd::load<IntL>(shown);
                auto take = simd::toIntMask(active);
                if (st.depthFunc == CompareFunc::Equal) take = take && was < IntL(0);
                simd::store(simd::select(take, IntL(program.ref), was), shown);
            }
            if constexpr (P::kShades) {
                if (simd::none(active)) continue;
                shadeBlock(tt, st, program, px, py, coverage, z, active, fb, tile, offset);
            }
        }
    }
    return fragments;
}

template <class P>
inline size_t walkBlocks(const TriangleInTile& tt, const PassState& st, const P& program,
                         Framebuffer& fb, int tile, int ox, int oy, int bx0, int by0, int bx1,
                         int by1, bool full) {
    if (st.stencil.enabled)
        return walkBlocks<P, true>(tt, st, program, fb, tile, ox, oy, bx0, by0, bx1, by1, full);
    return walkBlocks<P, false>(tt, st, program, fb, tile, ox, oy, bx0, by0, bx1, by1, full);
}

template <class P>
size_t rasterizeTriangleInTile(const TriangleSetup& t, const ClipBarycentrics* clip,
                               const PassState& st, const P& program, Framebuffer& fb, int tile,
                               int ox, int oy) {
    TriangleInTile tt;
    tt.t = &t;
    tt.clip = clip;
    constexpr int64_t kClamp = int64_t(1) << 30;
    for (int e = 0; e < 3; ++e) {
        int64_t v = int64_t(t.edgeA[e]) * ox + int64_t(t.edgeB[e]) * oy + t.edgeC[e];
        tt.edgeAtOrigin[e] = int32_t(std::clamp(v, -kClamp, kClamp));
        tt.laneStep[e] = IntL(t.edgeA[e]) * laneXs() + IntL(t.edgeB[e]) * laneYs();
    }
    tt.zLane = t.zdx * laneXf() + t.zdy * laneYf();
    // The triangle's bounding box inside this tile, in blocks.
    const int x0 = std::max<int>(t.minX, ox) - ox,
              x1 = std::min<int>(t.maxX, ox + kTileSize - 1) - ox;
    const int y0 = std::max<int>(t.minY, oy) - oy,
              y1 = std::min<int>(t.maxY, oy + kTileSize - 1) - oy;
    const int bx0 = x0 / kBlockSize, bx1 = x1 / kBlockSize;
    const int by0 = y0 / kBlockSize, by1 = y1 / kBlockSize;
    constexpr int kSub = 4;  // blocks per 16×16 sub-tile side
    if (bx1 - bx0 < kSub && by1 - by0 < kSub)
        return walkBlocks(tt, st, program, fb, tile, ox, oy, bx0, by0, bx1, by1, false);

    // Larger triangles: classify 16×16 sub-tiles by the edge values at their corners.
    size_t fragments = 0;
    constexpr int kSubPixels = kSub * kBlockSize;
    for (int sy = by0 / kSub; sy <= by1 / kSub; ++sy)
        for (int sx = bx0 / kSub; sx <= bx1 / kSub; ++sx) {
            bool reject = false, full = true;
            for (int e = 0; e < 3 && !reject; ++e) {
                int32_t a = t.edgeA[e], b = t.edgeB[e];
                int32_t corner = tt.edgeAtOrigin[e] + a * sx * kSubPixels + b * sy * kSubPixels;
                int32_t hi =
                    corner + std::max(a, 0) * (kSubPixels - 1) + std::max(b, 0) * (kSubPixels - 1);
                int32_t lo =
                    corner + std::min(a, 0) * (kSubPixels - 1) + std::min(b, 0) * (kSubPixels - 1);
                if (hi < 0) reject = true;
                if (lo < 0) full = false;
            }
            if (reject) continue;
            int cx0 = std::max(bx0, sx * kSub), cx1 = std::min(bx1, sx * kSub + kSub - 1);
            int cy0 = std::max(by0, sy * kSub), cy1 = std::min(by1, sy * kSub + kSub - 1);
            fragments += walkBlocks(tt, st, program, fb, tile, ox, oy, cx0, cy0, cx1, cy1, full);
        }
    return fragments;
}

// A program may define `void prefetch(const TriangleSetup&) const`: packed shading calls it for
// the triangles of the next block, to fetch what shade() will read for them.
template <class P>
concept PrefetchingProgram = requires(const P& p, const TriangleSetup& t) {
    p.prefetch(t);
};

// Packed shading (PassState::packFragments) of one tile, for P = the pass's program: the
// tile's triangles through a VisibilityRecorder walk (depth, stencil, the last passing
// triangle per pixel), then each block's shown fragments in groups: the lanes of one triangle,
// or, where P packs the draw, of all the block's triangles of that draw and facing. The group's
// barycentrics and depths are those the walk would have handed P (packedFragments).
inline constexpr int kPackedBatchBits = 16;  // a reference: batch << 16 | set-up index

struct PackedRun {
    const TriangleSetup* triangle;
    const ClipBarycentrics* clip;
    uint32_t lanes;
};

// The Fragments of a packed group in block (bx, by) of the tile at (ox, oy), all but the
// barycentrics (packedBarycentrics). Depths: `depthBlock`, the block's depth buffer, where it
// holds the passing fragments' depths (a pass that writes depth, or tests Equal); otherwise
// each run's plane, as the walk computes it (possibly rounded differently: GCC may contract
// the sums into FMAs differently here). Out of line, as packedBarycentrics: inlined into
// shadeShown, the flattening no longer applies and GCC left the simd operators as calls (perf).
[[gnu::noinline]] LUCERNA_FLATTEN inline void packedFragments(
    std::span<const PackedRun> runs, int ox, int oy, int bx, int by, uint32_t group,
    const float* depthBlock, TriangleRun* triangles, Fragments& f) {
    const int px = ox + bx * kBlockSize, py = oy + by * kBlockSize;
    const TriangleSetup& t0 = *runs[0].triangle;
    f.triangle = &t0;
    f.x = px;
    f.y = py;
    f.coverage = f.active = simd::maskFromBits(group);
    f.frontFacing = t0.frontFacing != 0;
    if (depthBlock) {
        f.depth = simd::load(depthBlock);
    } else {
        for (size_t r = 0; r < runs.size(); ++r) {
            const TriangleSetup& t = *runs[r].triangle;
            const FloatL z = blockDepth(depthAtOrigin(t, ox, oy), t.zdx, t.zdy,
                                        t.zdx * laneXf() + t.zdy * laneYf(), bx, by);
            if (r == 0)
                f.depth = z;
            else
                f.depth = simd::select(simd::maskFromBits(runs[r].lanes), z, f.depth);
        }
    }
    f.b0 = f.b1 = f.b2 = FloatL(0.0f);
    if (runs.size() > 1) {
        for (size_t r = 0; r < runs.size(); ++r)
            triangles[r] = {runs[r].triangle, simd::maskFromBits(runs[r].lanes)};
        f.runs = std::span<const TriangleRun>(triangles, runs.size());
    }
}
// The group's barycentrics: every lane gets the first run's, the other runs' lanes then their
// own (the function the walk's shading uses: the same bits).
[[gnu::noinline]] LUCERNA_FLATTEN inline void packedBarycentrics(std::span<const PackedRun> runs,
                                                                 Fragments& f) {
    blockBarycentrics(*runs[0].triangle, runs[0].clip, f.x, f.y, f);
    for (size_t r = 1; r < runs.size(); ++r) {
        Fragments g;
        blockBarycentrics(*runs[r].triangle, runs[r].clip, f.x, f.y, g);
        const MaskL m = simd::maskFromBits(runs[r].lanes);
        f.b0 = simd::select(m, g.b0, f.b0);
        f.b1 = simd::select(m, g.b1, f.b1);
        f.b2 = simd::select(m, g.b2, f.b2);
    }
}

// A program may define `bool needsBarycentrics(const Fragments&) const`: packed shading asks
// it before interpolating (f has all but b0, b1, b2, which are 0), and where it answers false
// (a colour that depends on no attribute, such as the unlit path of a tile without lights)
// shade() gets them as 0.
template <class P>
concept BarycentricsOptional = requires(const P& p, const Fragments& f) {
    { p.needsBarycentrics(f) } -> std::same_as<bool>;
};

template <class P>
size_t rasterizeTile(const BinnedGeometry& geo, int tile, const PassState& st, const P& program,
                     Framebuffer& fb);

// The packed shading of one tile's shown fragments (`shown`: the tile's triangle references,
// −1 for none), as rasterizeTilePacked describes; returns their count. depthKept: the depth
// buffer holds each shown fragment's depth.
template <class P>
size_t shadeShown(const BinnedGeometry& geo, int tile, const PassState& st, const P& program,
                  Framebuffer& fb, const int32_t* shown, bool depthKept) {
    const int ox = (tile % geo.tilesX) * kTileSize, oy = (tile / geo.tilesX) * kTileSize;
    const auto setupOf = [&](int32_t ref) -> const TriangleSetup& {
        return geo.batches[size_t(ref) >> kPackedBatchBits]
            .setups[size_t(ref) & ((1u << kPackedBatchBits) - 1)];
    };
    const auto clipOf = [&](int32_t ref, const TriangleSetup& t) -> const ClipBarycentrics* {
        if (t.clipIndex == kNotClipped) return nullptr;
        return &geo.batches[size_t(ref) >> kPackedBatchBits].clipBarycentrics[t.clipIndex];
    };
    size_t fragments = 0;
    for (int block = 0; block < kBlocksPerTileSide * kBlocksPerTileSide; ++block) {
        const int offset = block * simd::kLanes;
        const int32_t* refs = shown + offset;
        if (block + 2 < kBlocksPerTileSide * kBlocksPerTileSide) {
            // The set-ups are scattered over the batches: fetch those of a block ahead (its
            // first and last lanes' triangles; most blocks show one to four), and, once they
            // are in cache, what the program will read through them (its vertex attributes).
            for (const int32_t ahead : {refs[2 * simd::kLanes], refs[3 * simd::kLanes - 1]})
                if (ahead >= 0) {
                    const TriangleSetup& t = setupOf(ahead);
                    simd::prefetch(&t);
                    simd::prefetch(t.shadingEnd());
                }
            if constexpr (PrefetchingProgram<P>)
                for (const int32_t next : {refs[simd::kLanes], refs[2 * simd::kLanes - 1]})
                    if (next >= 0) program.prefetch(setupOf(next));
        }
        const uint32_t shownLanes = ((1u << simd::kLanes) - 1) & ~simd::equalBits(refs, -1);
        if (!shownLanes) continue;
        fragments += size_t(std::popcount(shownLanes));
        const int bx = block % kBlocksPerTileSide, by = block / kBlocksPerTileSide;
        // The block's colour, group by group in registers, then written once: a block every
        // lane of which is shown is stored whole (no read of the cleared colour it replaces,
        // which the clear's streaming stores left in memory), others merge with the buffer.
        ColorL color;
        bool firstGroup = true;
        uint32_t todo = shownLanes;
        while (todo) {
            // The group of the first lane left: its triangle's lanes, and with a packing
            // program every other triangle's of the same draw and facing.
            const int32_t first = refs[std::countr_zero(todo)];
            const TriangleSetup& t0 = setupOf(first);
            const bool pack = packsDraw(program, t0.drawId);
            PackedRun runs[simd::kLanes];
            int runCount = 0;
            uint32_t group = 0;
            for (uint32_t scan = todo; scan;) {
                const int32_t ref = refs[std::countr_zero(scan)];
                const uint32_t lanes = simd::equalBits(refs, ref);
                scan &= ~lanes;
                const TriangleSetup& t = setupOf(ref);
                if (ref != first &&
                    !(pack && t.drawId == t0.drawId && t.frontFacing == t0.frontFacing))
                    continue;
                runs[runCount++] = {&t, clipOf(ref, t), lanes};
                group |= lanes;
                if (!pack) break;
            }
            todo &= ~group;

            TriangleRun triangles[simd::kLanes];
            Fragments f;
            const std::span<const PackedRun> groupRuns(runs, size_t(runCount));
            packedFragments(groupRuns, ox, oy, bx, by, group,
                            depthKept ? fb.depth(tile) + offset : nullptr, triangles, f);
            bool interpolate = true;
            if constexpr (BarycentricsOptional<P>) interpolate = program.needsBarycentrics(f);
            if (interpolate) packedBarycentrics(groupRuns, f);
            ColorL c;
            program.shade(f, firstGroup ? color : c);
            if (firstGroup) {
                firstGroup = false;
            } else {
                color.r = simd::select(f.active, c.r, color.r);
                color.g = simd::select(f.active, c.g, color.g);
                color.b = simd::select(f.active, c.b, color.b);
                color.a = simd::select(f.active, c.a, color.a);
            }
        }
        if (!st.colorWrite) continue;
        float* planes[4] = {fb.color(tile, 0) + offset, fb.color(tile, 1) + offset,
                            fb.color(tile, 2) + offset, fb.color(tile, 3) + offset};
        if (shownLanes == (1u << simd::kLanes) - 1) {
            simd::store(color.r, planes[0]);
            simd::store(color.g, planes[1]);
            simd::store(color.b, planes[2]);
            simd::store(color.a, planes[3]);
        } else {
            blendAndWrite(BlendMode::None, simd::maskFromBits(shownLanes), color, planes[0],
                          planes[1], planes[2], planes[3]);
        }
    }
    return fragments;
}

template <class P>
size_t rasterizeTilePacked(const BinnedGeometry& geo, int tile, const PassState& st,
                           const P& program, Framebuffer& fb) {
    alignas(64) static thread_local int32_t shown[kPixelsPerTile];
    std::fill(std::begin(shown), std::end(shown), -1);
    const size_t fragments = rasterizeTile(geo, tile, st, VisibilityRecorder{shown, 0}, fb);
    shadeShown(geo, tile, st, program, fb, shown,
               st.depthWrite || st.depthFunc == CompareFunc::Equal);
    return fragments;
}

// Whether every set-up of `geo` is addressable by a packed reference.
inline bool referencesFit(const BinnedGeometry& geo) {
    if (geo.batchCount >= (size_t(1) << (31 - kPackedBatchBits))) return false;
    for (size_t b = 0; b < geo.batchCount; ++b)
        if (geo.batches[b].setups.size() > (size_t(1) << kPackedBatchBits)) return false;
    return true;
}

// Whether a pass over `geo` can run packed: the flag, a shading program, no blending, and
// every set-up addressable by a reference.
inline bool runsPacked(const BinnedGeometry& geo, const PassState& st) {
    return st.packFragments && st.blend == BlendMode::None && referencesFit(geo);
}

template <class P>
size_t rasterizeTile(const BinnedGeometry& geo, int tile, const PassState& st, const P& program,
                     Framebuffer& fb) {
    const int ox = (tile % geo.tilesX) * kTileSize, oy = (tile / geo.tilesX) * kTileSize;
    size_t fragments = 0;
    // A tile's depth (16 KB) left the caches since the previous wave. When many triangles
    // will walk over it, fetch all of it at once: 256 overlapping misses instead of one
    // serialised miss per block the first triangle on it touches.
    size_t binned = 0;
    for (size_t b = 0; b < geo.batchCount; ++b)
        binned += geo.batches[b].binStart[tile + 1] - geo.batches[b].binStart[tile];
    if (binned >= 32) {
        const char* depth = reinterpret_cast<const char*>(fb.depth(tile));
        for (int line = 0; line < kPixelsPerTile * int(sizeof(float)); line += 64)
            __builtin_prefetch(depth + line, 1);
    }
    for (size_t b = 0; b < geo.batchCount; ++b) {
        const Batch& batch = geo.batches[b];
        const uint32_t begin = batch.binStart[tile], end = batch.binStart[tile + 1];
        for (uint32_t i = begin; i < end; ++i) {
            // A bin's setups are scattered over the batch (up to 480 KB): fetch a few ahead so
            // the walk is not bound by memory latency.
            constexpr uint32_t kAhead = 6;
            if (i + kAhead < end) {
                const char* next =
                    reinterpret_cast<const char*>(&batch.setups[batch.binTriangles[i + kAhead]]);
                __builtin_prefetch(next);
                __builtin_prefetch(next + 64);
            }
            const uint32_t index = batch.binTriangles[i];
            const TriangleSetup& t = batch.setups[index];
            const ClipBarycentrics* clip =
                t.clipIndex == kNotClipped ? nullptr : &batch.clipBarycentrics[t.clipIndex];
            if constexpr (kRecords<P>)
                fragments += rasterizeTriangleInTile(
                    t, clip, st,
                    VisibilityRecorder{program.shown,
                                       int32_t(b << kPackedBatchBits | size_t(index))},
                    fb, tile, ox, oy);
            else
                fragments += rasterizeTriangleInTile(t, clip, st, program, fb, tile, ox, oy);
        }
    }
    return fragments;
}

}  // namespace detail

inline FloatL Fragments::pixelX() const {
    return float(x) + 0.5f + detail::laneXf();
}
inline FloatL Fragments::pixelY() const {
    return float(y) + 0.5f + detail::laneYf();
}

// The set-up of one pass kept for later passes over the same draws: Rasterizer::drawRetained
// and prepassVisible fill one, redraw and shadeVisible take it back. The caller owns it and
// passes it on within the frame; it names what the rasterizer kept by a serial number, not by
// the draws' address. It stays valid until that rasterizer next sets up geometry (any draw,
// drawRetained or prepassVisible); a pass given a handle that is no longer valid (or an empty
// one) sets its draws up again, so it costs time, never a wrong image.
class RetainedPass {
public:
    RetainedPass() = default;  // keeps nothing

private:
    friend class Rasterizer;
    uint64_t serial_ = 0;  // the rasterizer's set-up it names; 0: none
    int width_ = 0, height_ = 0;
    bool visible_ = false;  // prepassVisible kept the shown triangles
};

// Runs the geometry stage and then the raster stage of one pass into `fb`. Keeps its binning
// buffers between calls.
class Rasterizer {
public:
    static constexpr size_t kWaveTriangles = 16 * kBatchSize;

    template <FragmentProgram P>
    RasterStats draw(const ThreadPool& pool, std::span<const DrawCall> draws,
                     const PassState& state, const P& program, Framebuffer& fb) {
        ++serial_;  // the binned geometry is replaced: earlier handles no longer name it
        RasterStats stats;
        tileFragments_.assign(size_t(fb.tileCount()), 0);
        // The pass runs in waves of kWaveTriangles: set up and bin a wave, rasterize it, go on.
        // A wave's setups (~7 MB) stay in cache between the two stages, and memory does not
        // grow with the scene. Waves run in order, so submission order is kept.
        const size_t total = totalTriangles(draws);
        Timer projectTimer;
        projectVertices(pool, draws, fb.width(), fb.height(), binned_);
        stats.setupMs += projectTimer.elapsedMs();
        for (size_t first = 0; first < total || first == 0; first += kWaveTriangles) {
            Timer setupTimer;
            setupAndBinRange(pool, draws, first, std::min(total, first + kWaveTriangles), binned_);
            stats.setupMs += setupTimer.elapsedMs();
            GeometryStats g = binned_.stats();
            stats.trianglesIn += g.trianglesIn;
            stats.trianglesSetUp += g.trianglesSetUp;

            Timer rasterTimer;
            rasterizeTiles(pool, state, program, fb);
            stats.rasterMs += rasterTimer.elapsedMs();
            if (total == 0) break;
        }
        for (size_t f : tileFragments_) stats.fragments += f;
        return stats;
    }

    // Like draw, but the whole pass is set up in one wave and its binned geometry is kept
    // (`kept` names it), so that redraw() rasterizes the same draws again without the geometry
    // stage: a depth pre-pass and then a shading pass over the same objects (Forward+,
    // clustered, forward's --depth-prepass) set up each triangle once. Costs about 136 bytes
    // per set-up triangle held until the next pass (25 MB for the 205,704-triangle atrium).
    template <FragmentProgram P>
    RasterStats drawRetained(const ThreadPool& pool, std::span<const DrawCall> draws,
                             const PassState& state, const P& program, Framebuffer& fb,
                             RetainedPass& kept) {
        RasterStats stats = setUpRetained(pool, draws, fb, kept);
        rasterizeRetained(pool, state, program, fb, stats);
        return stats;
    }

    // Rasterizes the geometry `kept` names (set up by drawRetained or prepassVisible from these
    // same draws, unchanged since, into a frame buffer of the same size) with another state and
    // program; setupMs is 0: no triangle is set up again. A handle that is no longer valid
    // (RetainedPass) makes it draw().
    template <FragmentProgram P>
    RasterStats redraw(const ThreadPool& pool, const RetainedPass& kept,
                       std::span<const DrawCall> draws, const PassState& state, const P& program,
                       Framebuffer& fb) {
        if (!holds(kept, fb) || draws.empty()) return draw(pool, draws, state, program, fb);
        RasterStats stats;
        rasterizeRetained(pool, state, program, fb, stats);
        return stats;
    }

    // A depth pre-pass (depth and stencil only) that keeps its geometry like drawRetained and,
    // per pixel, the triangle of the last fragment to pass. With depth test LessEqual that is
    // the last drawn of the pixel's nearest fragments: the fragment a redraw with depth test
    // Equal would leave there. shadeVisible() then shades those without walking the triangles
    // again. Memory: 4 bytes per pixel of the padded tiles (3.9 MB at 1280×720), kept.
    RasterStats prepassVisible(const ThreadPool& pool, std::span<const DrawCall> draws,
                               const PassState& state, Framebuffer& fb, RetainedPass& kept) {
        RasterStats stats = setUpRetained(pool, draws, fb, kept);
        if (!detail::referencesFit(binned_)) {
            rasterizeRetained(pool, state, DepthOnlyProgram{}, fb, stats);
            return stats;
        }
        shown_.resize(size_t(fb.tileCount()) * kPixelsPerTile);
        overRetained(fb, stats, [&] {
            forEachTile(pool, fb, [&](int tile) {
                int32_t* shown = shown_.data() + size_t(tile) * kPixelsPerTile;
                std::fill(shown, shown + kPixelsPerTile, -1);
                return detail::rasterizeTile(binned_, tile, state,
                                             detail::VisibilityRecorder{shown, 0}, fb);
            });
        });
        kept.visible_ = true;
        return stats;
    }

    // Shades with `program` each pixel's fragment that `kept` names (kept by prepassVisible of
    // these same draws, into the same frame buffer, its depth unchanged since), in packed calls
    // (PassState::packFragments): what redraw() with depth test Equal, no depth writes and
    // packing gives, without walking a triangle. Otherwise (no visibility kept, or a handle no
    // longer valid) it is that redraw.
    template <FragmentProgram P>
    RasterStats shadeVisible(const ThreadPool& pool, const RetainedPass& kept,
                             std::span<const DrawCall> draws, const P& program, Framebuffer& fb) {
        PassState state;
        state.depthFunc = CompareFunc::Equal;
        state.depthWrite = false;
        state.packFragments = true;
        if (!holds(kept, fb) || !kept.visible_ || draws.empty())
            return redraw(pool, kept, draws, state, program, fb);
        RasterStats stats;
        overRetained(fb, stats, [&] {
            forEachTile(
                pool, fb,
                [&](int tile) {
                    return detail::shadeShown(binned_, tile, state, program, fb,
                                              shown_.data() + size_t(tile) * kPixelsPerTile, true);
                },
                detail::kFlushesDenormals<P>);
        });
        return stats;
    }

    // Bytes held for the kept visibility (prepassVisible).
    size_t visibilityBytes() const { return shown_.capacity() * sizeof(int32_t); }

    const BinnedGeometry& binned() const { return binned_; }

private:
    // The geometry stage of the whole pass in one wave, kept and named by `kept`
    // (drawRetained, prepassVisible).
    RasterStats setUpRetained(const ThreadPool& pool, std::span<const DrawCall> draws,
                              const Framebuffer& fb, RetainedPass& kept) {
        ++serial_;
        RasterStats stats;
        Timer setupTimer;
        projectVertices(pool, draws, fb.width(), fb.height(), binned_);
        setupAndBinRange(pool, draws, 0, totalTriangles(draws), binned_);
        stats.setupMs = setupTimer.elapsedMs();
        kept = {};
        kept.serial_ = serial_;
        kept.width_ = fb.width();
        kept.height_ = fb.height();
        return stats;
    }

    // Whether the binned geometry is still the set-up `kept` names, for a frame buffer of fb's
    // size.
    bool holds(const RetainedPass& kept, const Framebuffer& fb) const {
        return kept.serial_ != 0 && kept.serial_ == serial_ && kept.width_ == fb.width() &&
               kept.height_ == fb.height();
    }

    template <FragmentProgram P>
    void rasterizeRetained(const ThreadPool& pool, const PassState& state, const P& program,
                           Framebuffer& fb, RasterStats& stats) {
        overRetained(fb, stats, [&] { rasterizeTiles(pool, state, program, fb); });
    }

    // A pass over the kept geometry: `run` rasterizes its tiles (forEachTile); the stats get
    // the triangle counts, the raster time and the fragments.
    template <class Run>
    void overRetained(const Framebuffer& fb, RasterStats& stats, const Run& run) {
        const GeometryStats g = binned_.stats();
        stats.trianglesIn = g.trianglesIn;
        stats.trianglesSetUp = g.trianglesSetUp;
        tileFragments_.assign(size_t(fb.tileCount()), 0);
        Timer rasterTimer;
        run();
        stats.rasterMs = rasterTimer.elapsedMs();
        for (size_t f : tileFragments_) stats.fragments += f;
    }

    // tileFn(tile) for every tile, in parallel; its fragment counts add to tileFragments_.
    // flushDenormals: each worker runs its tiles under simd::FlushDenormals.
    template <class TileFn>
    void forEachTile(const ThreadPool& pool, const Framebuffer& fb, const TileFn& tileFn,
                     bool flushDenormals = false) {
        pool.parallelFor(fb.tileCount(), 1, [&](int64_t begin, int64_t end) {
            const simd::FlushDenormals ftz(flushDenormals);
            for (int64_t tile = begin; tile < end; ++tile)
                tileFragments_[size_t(tile)] += tileFn(int(tile));
        });
    }

    // The raster stage over the binned geometry, tiles in parallel.
    template <FragmentProgram P>
    void rasterizeTiles(const ThreadPool& pool, const PassState& state, const P& program,
                        Framebuffer& fb) {
        if constexpr (P::kShades)
            if (detail::runsPacked(binned_, state))
                return forEachTile(
                    pool, fb,
                    [&](int tile) {
                        return detail::rasterizeTilePacked(binned_, tile, state, program, fb);
                    },
                    detail::kFlushesDenormals<P>);
        forEachTile(
            pool, fb,
            [&](int tile) { return detail::rasterizeTile(binned_, tile, state, program, fb); },
            detail::kFlushesDenormals<P>);
    }

    BinnedGeometry binned_;
    AlignedVector<int32_t> shown_;  // prepassVisible: per pixel, tile by tile
    uint64_t serial_ = 0;           // counts the set-ups of binned_ (RetainedPass)
    std::vector<size_t> tileFragments_;
};

}  // namespace lucerna::raster
