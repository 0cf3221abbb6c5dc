// Fog settings (DESIGN §4): c = f·cs + (1 − f)·cf, with f clamped to [0, 1].
#pragma once

#include "core/enum_names.h"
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

inline constexpr EnumName<Fog::Mode> kFogModeNames[] = {{Fog::Mode::None, "none"},
                                                        {Fog::Mode::Linear, "linear"},
                                                        {Fog::Mode::Exponential, "exp"},
                                                        {Fog::Mode::Exponential2, "exp2"}};
constexpr EnumInfo<Fog::Mode> enumInfo(Fog::Mode) {
    return {"fog mode", kFogModeNames};
}
inline constexpr EnumName<Fog::Distance> kFogDistanceNames[] = {{Fog::Distance::Plane, "plane"},
                                                                {Fog::Distance::Radial, "radial"}};
constexpr EnumInfo<Fog::Distance> enumInfo(Fog::Distance) {
    return {"fog distance", kFogDistanceNames};
}

}  // namespace lucerna
