// What the ray-traced methods add their samples to, and what they count: per pixel the sum of
// its samples' radiance (double, so a progressive render of 10⁵ samples loses nothing) and the
// number of samples, the same for every pixel; the rays traced by kind.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "math/vec.h"

namespace lucerna::global {

struct Accumulation {
    int width = 0, height = 0;
    int64_t samples = 0;      // per pixel, so far
    std::vector<double> sum;  // RGB per pixel, row-major from the top row

    void reset(int w, int h) {
        width = w, height = h, samples = 0;
        sum.assign(size_t(w) * size_t(h) * 3, 0.0);
    }
    Color3f mean(size_t pixel) const {
        const double s = samples > 0 ? 1.0 / double(samples) : 0.0;
        return {float(sum[3 * pixel] * s), float(sum[3 * pixel + 1] * s),
                float(sum[3 * pixel + 2] * s)};
    }
};

// Rays traced, by kind (relaxed atomics: a few adds per packet).
struct TraceCounters {
    std::atomic<int64_t> primary{0};       // camera rays
    std::atomic<int64_t> secondary{0};     // reflected and refracted rays (Whitted, distributed)
    std::atomic<int64_t> shadow{0};        // shadow rays
    std::atomic<int64_t> pathVertices{0};  // path tracer: surface interactions
    void add(std::atomic<int64_t>& c, int64_t n) { c.fetch_add(n, std::memory_order_relaxed); }
};

}  // namespace lucerna::global
