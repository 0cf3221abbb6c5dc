// Axis-aligned bounding box. An empty box has min > max and grows by union.
#pragma once

#include <limits>

#include "math/vec.h"

namespace lucerna {

struct Bounds3f {
    Vec3f lo{std::numeric_limits<float>::infinity()};
    Vec3f hi{-std::numeric_limits<float>::infinity()};

    constexpr bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
    constexpr void expand(Vec3f p) {
        lo = min(lo, p);
        hi = max(hi, p);
    }
    constexpr void expand(const Bounds3f& b) {
        lo = min(lo, b.lo);
        hi = max(hi, b.hi);
    }
    constexpr Vec3f center() const { return (lo + hi) * 0.5f; }
    constexpr Vec3f extent() const { return hi - lo; }
    // The eight corners, bit i of the index choosing hi for axis i.
    constexpr Vec3f corner(int i) const {
        return {(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z};
    }
};

}  // namespace lucerna
