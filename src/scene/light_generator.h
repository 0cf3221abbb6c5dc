// Many lights in a few lines: `count` point lights at seeded random positions inside a box,
// with ranges and colours drawn uniformly from intervals. Deterministic for a seed on every
// machine (PCG32, core/rng.h). Used by scene files ([[light_generator]]) and benchmarks.
#pragma once

#include <cstdint>
#include <vector>

#include "math/bounds.h"
#include "scene/light.h"

namespace lucerna {

struct LightGeneratorSpec {
    int count = 16;
    uint64_t seed = 1;
    Bounds3f bounds{{-10, 0, -10}, {10, 5, 10}};
    float rangeMin = 1.0f, rangeMax = 2.0f;  // uniform range interval, world units
    Color3f colorMin{0.2f}, colorMax{1.0f};  // per-channel uniform colour interval
    float intensity = 1.0f;
    Attenuation::Model attenuation = Attenuation::Model::None;  // always times the range window
};

// Throws Error for count outside 0..1,000,000, an empty, inverted or non-finite box, a range
// interval with rangeMin <= 0 or rangeMin > rangeMax, a bad colour interval, or a negative
// intensity. Attenuation::Model::Polynomial uses 1/(1 + d²).
std::vector<Light> generateLights(const LightGeneratorSpec& spec);

}  // namespace lucerna
