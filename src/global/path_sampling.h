// The path tracer's sample points: PixelSequence::point2 (sample_sequence.h) bit for bit, with
// the second Sobol dimension from byte tables instead of a loop over the index's bits. The
// scrambled index is random, so the loop's 32 data-dependent branches mispredict half the time;
// the generator matrix is linear over GF(2), so sobol1(i) is the XOR of the tables' entries for
// i's four bytes, stored bit-reversed for the scramble. Cost: ~50 integer operations and 4
// loads per 2D point.
#pragma once

#include <array>
#include <cstdint>

#include "global/sample_sequence.h"

namespace lucerna::global {

namespace detail {
// Bit-reversed sobol1 of each byte at each position (bit reversal, like the generator matrix,
// is linear over XOR).
struct Sobol1Tables {
    std::array<std::array<uint32_t, 256>, 4> t{};
    constexpr Sobol1Tables() {
        for (uint32_t k = 0; k < 4; ++k)
            for (uint32_t b = 0; b < 256; ++b) {
                uint32_t r = 0, v = 1u << 31u;  // sobol1(b << 8k), as sample_sequence.h
                for (uint32_t index = b << (8u * k); index; index >>= 1u, v ^= v >> 1u)
                    if (index & 1u) r ^= v;
                uint32_t rev = 0;
                for (uint32_t j = 0; j < 32; ++j) rev |= ((r >> j) & 1u) << (31u - j);
                t[k][b] = rev;
            }
    }
};
inline constexpr Sobol1Tables kSobol1Tables{};

// owenScramble(x, seed) = reverseBits(mix(reverseBits(x) + seed)).
inline uint32_t owenMix(uint32_t x) {
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}
}  // namespace detail

// reverseBits(sobol1(i)), from the tables.
inline uint32_t sobol1Reversed(uint32_t i) {
    const auto& t = detail::kSobol1Tables.t;
    return t[0][i & 0xFFu] ^ t[1][(i >> 8u) & 0xFFu] ^ t[2][(i >> 16u) & 0xFFu] ^ t[3][i >> 24u];
}
inline uint32_t sobol1Table(uint32_t i) {
    return reverseBits(sobol1Reversed(i));
}

// PixelSequence(pixel, seed).point2(sample, pair), the same bits: the index shuffle, then
// owenScramble(sobol0(i)) = reverseBits(mix(i + seed)) since sobol0 reverses the bits, and
// owenScramble(sobol1(i)) from the reversed table.
inline Vec2f samplePoint2(const PixelSequence& seq, uint32_t sample, uint32_t pair) {
    const uint32_t s = hashCombine(seq.seed, pair);
    const uint32_t i = owenScramble(sample, hash32(s));
    return {toUnit(reverseBits(detail::owenMix(i + hash32(s ^ 0xa511e9b3u)))),
            toUnit(reverseBits(detail::owenMix(sobol1Reversed(i) + hash32(s ^ 0x63d83595u))))};
}

}  // namespace lucerna::global
