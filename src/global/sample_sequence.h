// The sample points of the ray-traced methods: an Owen-scrambled Sobol sequence per pixel, in
// pairs of dimensions, each pair decorrelated from the others by its own shuffle of the sample
// index; and the pixel filters' sampling.
//
// Sources: I. M. Sobol', "On the distribution of points in a cube and the approximate
// evaluation of integrals", 1967 (the first two dimensions: the van der Corput sequence and the
// Pascal-matrix dimension, a (0, 2)-sequence in base 2); A. B. Owen, "Randomly permuted
// (t,m,s)-nets and (t,s)-sequences", 1995 (nested uniform scrambling); B. Burley, "Practical
// Hash-based Owen Scrambling", JCGT 9(4), 2020 (the hash-based scramble and the shuffled index
// per dimension pair, "padding"); S. Laine, T. Karras, "Stratified Sampling for Stochastic
// Transparency", EGSR 2011 (the permutation hash).
//
// Determinism: point(pixel, sample, dimension) is a pure function of the three and the seed —
// the same for any thread count, tile order or number of samples asked for, so a progressive
// render that adds samples 16..31 to samples 0..15 gives the image a 32-sample render gives.
// Every prefix of 4^k samples of a pair is stratified in each of the 4^k elementary intervals
// of both dimensions (the (0, 2) property survives Owen scrambling).
// Cost: ~30 integer operations per 2D point.
#pragma once

#include <cmath>
#include <cstdint>

#include "math/sampling.h"
#include "math/vec.h"
#include "scene/render_settings.h"

namespace lucerna::global {

// A 32-bit integer hash (Wellons' "lowbias32").
inline uint32_t hash32(uint32_t x) {
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}
inline uint32_t hashCombine(uint32_t seed, uint32_t v) {
    return seed ^ (hash32(v) + 0x9e3779b9u + (seed << 6u) + (seed >> 2u));
}

// Nested uniform scramble of a 32-bit fraction (bit 31 the first binary digit): Burley's
// Laine–Karras permutation on the reversed bits, so each digit is flipped by a hash of the
// digits above it.
inline uint32_t laineKarras(uint32_t x);
inline uint32_t owenScramble(uint32_t x, uint32_t seed) {
    return reverseBits(laineKarras(reverseBits(x) + seed));
}

// The first two Sobol dimensions of point `index`, as 32-bit fractions.
inline uint32_t sobol0(uint32_t index) {
    return reverseBits(index);
}
// Dimension 1 is linear over GF(2) in the index's bits (direction numbers v₀ = 2³¹,
// v_{j+1} = v_j ⊕ v_j/2), and so is bit reversal: reverseBits(sobol1(i)) is the XOR of four
// table entries, one per byte of the index (the bit loop's 32 data-dependent branches
// mispredict half the time on a scrambled index). Stored reversed, for the scramble.
struct Sobol1Tables {
    uint32_t entry[4][256] = {};
    constexpr Sobol1Tables() {
        uint32_t v[32] = {};
        v[0] = 1u << 31u;
        for (int j = 1; j < 32; ++j) v[j] = v[j - 1] ^ (v[j - 1] >> 1u);
        for (int k = 0; k < 4; ++k)
            for (uint32_t b = 0; b < 256; ++b) {
                uint32_t r = 0;
                for (int j = 0; j < 8; ++j)
                    if (b & (1u << j)) r ^= v[8 * k + j];
                uint32_t reversed = 0;
                for (uint32_t j = 0; j < 32; ++j) reversed |= ((r >> j) & 1u) << (31u - j);
                entry[k][b] = reversed;
            }
    }
};
inline constexpr Sobol1Tables kSobol1Reversed{};
inline uint32_t sobol1Reversed(uint32_t index) {
    const auto& t = kSobol1Reversed.entry;
    return t[0][index & 0xFFu] ^ t[1][(index >> 8u) & 0xFFu] ^ t[2][(index >> 16u) & 0xFFu] ^
           t[3][index >> 24u];
}
inline uint32_t sobol1(uint32_t index) {
    return reverseBits(sobol1Reversed(index));
}

// The Laine–Karras permutation of owenScramble: owenScramble(x, seed) = reverseBits(
// laineKarras(reverseBits(x) + seed)).
inline uint32_t laineKarras(uint32_t x) {
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

inline float toUnit(uint32_t bits) {  // [0, 1), 24 bits
    return float(bits >> 8u) * (1.0f / 16777216.0f);
}

// The sample sequence of one pixel: point2(sample, pair) is the 2D point of dimension pair
// `pair` (0: the pixel filter, 1: the lens, 2, 3, ...: what each method draws next).
struct PixelSequence {
    uint32_t seed = 0;

    PixelSequence(uint32_t pixel, uint32_t globalSeed)
        : seed(hashCombine(hash32(globalSeed + 0x51ed27u), pixel)) {}

    Vec2f point2(uint32_t sample, uint32_t pair) const {
        const uint32_t s = hashCombine(seed, pair);
        const uint32_t i = owenScramble(sample, hash32(s));  // the pair's shuffle of the index
        // owenScramble(sobol0(i)) and owenScramble(sobol1(i)), the reversals folded (sobol0
        // is the reversal of i).
        return {toUnit(reverseBits(laineKarras(i + hash32(s ^ 0xa511e9b3u)))),
                toUnit(reverseBits(laineKarras(sobol1Reversed(i) + hash32(s ^ 0x63d83595u))))};
    }
    float point1(uint32_t sample, uint32_t pair) const { return point2(sample, pair).x; }
};

// An offset from the pixel centre, in pixels, drawn with the filter's density from a uniform
// point u ∈ [0, 1)² (filter importance sampling: every sample then weighs 1 and counts for its
// own pixel only).
inline float tentOffset(float u) {  // density 1 − |x| on [−1, 1]
    return u < 0.5f ? std::sqrt(2.0f * u) - 1.0f : 1.0f - std::sqrt(2.0f - 2.0f * u);
}
inline Vec2f filterOffset(PixelFilter filter, Vec2f u) {
    switch (filter) {
        case PixelFilter::Box:
            return {u.x - 0.5f, u.y - 0.5f};
        case PixelFilter::Tent:
            return {tentOffset(u.x), tentOffset(u.y)};
        case PixelFilter::Gaussian: {
            // Radially: r from the Gaussian's CDF truncated at 3σ = 1.5 pixels.
            constexpr float kSigma = 0.5f, kRadius = 1.5f;
            const float tail = 1.0f - std::exp(-kRadius * kRadius / (2 * kSigma * kSigma));
            const float r = kSigma * std::sqrt(-2.0f * std::log(1.0f - u.x * tail));
            const float phi = 2.0f * kPi * u.y;
            return {r * std::cos(phi), r * std::sin(phi)};
        }
    }
    return {0, 0};
}

}  // namespace lucerna::global
