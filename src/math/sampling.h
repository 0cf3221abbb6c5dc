// Sample points: the low-discrepancy sequences and the square-to-disk map that area lights
// (shading/illumination.cpp's fixed samples, raytrace/shadow_rays.cpp's stratified shadow rays)
// and the global methods draw from. Scalar; deterministic on every machine.
#pragma once

#include <cmath>
#include <cstdint>

#include "math/vec.h"

namespace lucerna {

// The 32 bits of x in reverse order.
inline uint32_t reverseBits(uint32_t x) {
    x = (x << 16u) | (x >> 16u);
    x = ((x & 0x00FF00FFu) << 8u) | ((x & 0xFF00FF00u) >> 8u);
    x = ((x & 0x0F0F0F0Fu) << 4u) | ((x & 0xF0F0F0F0u) >> 4u);
    x = ((x & 0x33333333u) << 2u) | ((x & 0xCCCCCCCCu) >> 2u);
    x = ((x & 0x55555555u) << 1u) | ((x & 0xAAAAAAAAu) >> 1u);
    return x;
}

// Van der Corput radical inverse in base 2, in [0, 1) with 24 bits: the second coordinate of
// the Hammersley point set (k + 0.5)/n, radicalInverse2(k).
inline float radicalInverse2(uint32_t i) {
    return float(reverseBits(i) >> 8) * (1.0f / 16777216.0f);
}

// Shirley & Chiu 1997, "A Low Distortion Map Between Disk and Square": [0,1)² → the unit disk,
// preserving strata (adjacent cells map to adjacent regions of equal area).
inline Vec2f concentricDisk(float u, float v) {
    const float a = 2 * u - 1, b = 2 * v - 1;
    if (a == 0 && b == 0) return {0, 0};
    float r, phi;
    if (std::abs(a) > std::abs(b)) {
        r = a;
        phi = (kPi / 4) * (b / a);
    } else {
        r = b;
        phi = kPi / 2 - (kPi / 4) * (a / b);
    }
    return {r * std::cos(phi), r * std::sin(phi)};
}

}  // namespace lucerna
