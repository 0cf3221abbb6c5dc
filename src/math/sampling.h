// Sample points: the low-discrepancy sequences and the square-to-disk map that area lights
// (shading/illumination.cpp's fixed samples, raytrace/shadow_rays.cpp's stratified shadow rays)
// and the global methods draw from. Scalar; deterministic on every machine.
#pragma once

#include <cmath>
#include <cstdint>

#include "math/vec.h"

namespace lucerna {

// Van der Corput radical inverse in base 2, in [0, 1) with 24 bits: the second coordinate of
// the Hammersley point set (k + 0.5)/n, radicalInverse2(k).
inline float radicalInverse2(uint32_t i) {
    i = (i << 16u) | (i >> 16u);
    i = ((i & 0x55555555u) << 1u) | ((i & 0xAAAAAAAAu) >> 1u);
    i = ((i & 0x33333333u) << 2u) | ((i & 0xCCCCCCCCu) >> 2u);
    i = ((i & 0x0F0F0F0Fu) << 4u) | ((i & 0xF0F0F0F0u) >> 4u);
    i = ((i & 0x00FF00FFu) << 8u) | ((i & 0xFF00FF00u) >> 8u);
    return float(i >> 8) * (1.0f / 16777216.0f);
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
