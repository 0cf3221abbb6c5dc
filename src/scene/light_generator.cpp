// Seeded point-light generator (light_generator.h) for the many-light benchmarks and scene
// files. The draw order is part of the contract, since it fixes which lights a seed gives:
// PCG32 seeded with spec.seed (default stream), then per light, in this order, position x, y,
// z, range, colour r, g, b, each one Rng::uniform(lo, hi) clamped to [lo, hi]. So the first
// n lights of a larger count are the n lights of count n. Cost: 7 draws per light.
//
// Attenuation: the model is spec.attenuation, always times the range window at the drawn
// range. Polynomial uses kc = 1, kl = 0, kq = 1, i.e. 1 / (1 + d²): inverse-square falloff
// without the singularity at the light (the spec has no coefficients).
#include "scene/light_generator.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/rng.h"

namespace lucerna {

namespace {

constexpr int kMaxGeneratedLights = 1'000'000;

// Uniform in [lo, hi]; the clamp keeps lo + (hi − lo)·u from rounding past hi.
float draw(Rng& rng, float lo, float hi) {
    return std::clamp(rng.uniform(lo, hi), lo, hi);
}

void validate(const LightGeneratorSpec& spec) {
    if (spec.count < 0 || spec.count > kMaxGeneratedLights)
        fail("light generator: count must be in [0, {}], got {}", kMaxGeneratedLights, spec.count);
    const Bounds3f& b = spec.bounds;
    if (!isFinite(b.lo) || !isFinite(b.hi) || !isFinite(b.hi - b.lo))
        fail("light generator: bounds must be finite, got [{}, {}, {}] .. [{}, {}, {}]", b.lo.x,
             b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
    // A flat box (lo == hi on an axis) is allowed: lights on a plane, a line or a point.
    if (b.empty())
        fail(
            "light generator: bounds are empty or inverted, expected lo <= hi on every axis, "
            "got [{}, {}, {}] .. [{}, {}, {}]",
            b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
    if (!(spec.rangeMin > 0) || !std::isfinite(spec.rangeMin))
        fail("light generator: rangeMin must be finite and > 0, got {}", spec.rangeMin);
    if (!std::isfinite(spec.rangeMax) || spec.rangeMin > spec.rangeMax)
        fail("light generator: rangeMax must be finite and >= rangeMin ({}), got {}", spec.rangeMin,
             spec.rangeMax);
    for (int c = 0; c < 3; ++c) {
        const float lo = spec.colorMin[c], hi = spec.colorMax[c];
        if (!(lo >= 0) || !std::isfinite(hi) || lo > hi)
            fail(
                "light generator: colour channel {} interval [{}, {}] must be finite with "
                "0 <= min <= max",
                c, lo, hi);
    }
    if (!(spec.intensity >= 0) || !std::isfinite(spec.intensity))
        fail("light generator: intensity must be finite and >= 0, got {}", spec.intensity);
}

}  // namespace

std::vector<Light> generateLights(const LightGeneratorSpec& spec) {
    validate(spec);
    Rng rng(spec.seed);
    std::vector<Light> lights;
    lights.reserve(size_t(spec.count));
    const Bounds3f& b = spec.bounds;
    for (int i = 0; i < spec.count; ++i) {
        Light light;
        light.name = "gen" + std::to_string(i);
        // Separate statements fix the draw order (function arguments have none).
        const float x = draw(rng, b.lo.x, b.hi.x);
        const float y = draw(rng, b.lo.y, b.hi.y);
        const float z = draw(rng, b.lo.z, b.hi.z);
        light.shape = PointLight{{x, y, z}};
        const float range = draw(rng, spec.rangeMin, spec.rangeMax);
        Color3f color;
        for (int c = 0; c < 3; ++c) color[c] = draw(rng, spec.colorMin[c], spec.colorMax[c]);
        light.setColor(color);
        light.intensity = spec.intensity;
        light.attenuation.model = spec.attenuation;
        if (spec.attenuation == Attenuation::Model::Polynomial) {
            light.attenuation.constant = 1.0f;
            light.attenuation.linear = 0.0f;
            light.attenuation.quadratic = 1.0f;
        }
        light.attenuation.range = range;
        lights.push_back(std::move(light));
    }
    return lights;
}

}  // namespace lucerna
