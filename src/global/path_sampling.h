// The path tracer's sample points: PixelSequence::point2 (sample_sequence.h) bit for bit, with
// the second Sobol dimension from byte tables instead of a loop over the index's bits. The
// scrambled index is random, so the loop's 32 data-dependent branches mispredict half the time;
// the generator matrix is linear over GF(2), so sobol1(i) is the XOR of the tables' entries for
// i's four bytes. Cost: ~60 integer operations and 4 loads per 2D point.
#pragma once

#include <array>
#include <cstdint>

#include "global/sample_sequence.h"

namespace lucerna::global {

namespace detail {
struct Sobol1Tables {
    std::array<std::array<uint32_t, 256>, 4> t{};
    constexpr Sobol1Tables() {
        for (uint32_t k = 0; k < 4; ++k)
            for (uint32_t b = 0; b < 256; ++b) {
                uint32_t r = 0, v = 1u << 31u;  // sobol1(b << 8k), as sample_sequence.h
                for (uint32_t index = b << (8u * k); index; index >>= 1u, v ^= v >> 1u)
                    if (index & 1u) r ^= v;
                t[k][b] = r;
            }
    }
};
inline constexpr Sobol1Tables kSobol1Tables{};
}  // namespace detail

inline uint32_t sobol1Table(uint32_t i) {
    const auto& t = detail::kSobol1Tables.t;
    return t[0][i & 0xFFu] ^ t[1][(i >> 8u) & 0xFFu] ^ t[2][(i >> 16u) & 0xFFu] ^ t[3][i >> 24u];
}

// PixelSequence(pixel, seed).point2(sample, pair), the same bits.
inline Vec2f samplePoint2(const PixelSequence& seq, uint32_t sample, uint32_t pair) {
    const uint32_t s = hashCombine(seq.seed, pair);
    const uint32_t i = owenScramble(sample, hash32(s));
    return {toUnit(owenScramble(sobol0(i), hash32(s ^ 0xa511e9b3u))),
            toUnit(owenScramble(sobol1Table(i), hash32(s ^ 0x63d83595u)))};
}

}  // namespace lucerna::global
