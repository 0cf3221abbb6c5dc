// Fog settings (DESIGN §4): c = f·cs + (1 − f)·cf, with f clamped to [0, 1].
#pragma once

#include "math/vec.h"

namespace lucerna {

struct Fog {
    enum class Mode {
        None,
        Linear,       // f = (end − z) / (end − start)
        Exponential,  // f = e^(−density·z)
        Exponential2  // f = e^(−(density·z)²)
    };
    enum class Distance {
        Plane,  // eye-plane depth (−z in view space)
        Radial  // Euclidean distance from the eye
    };
    Mode mode = Mode::None;
    Distance distance = Distance::Plane;
    Color3f color{0.5f};
    float start = 0.0f;
    float end = 100.0f;
    float density = 0.02f;
};

}  // namespace lucerna
