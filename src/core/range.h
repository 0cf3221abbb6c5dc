// A numeric constraint of a setting or a scene field, and its wording for "expected ..."
// messages ("a number >= 0", "a number in [0, 180]"). Used by the settings schema, the scene
// and saved-view readers, and the CLI.
#pragma once

#include <fmt/format.h>

#include <limits>
#include <string>

namespace lucerna {

struct Range {
    static constexpr double kInf = std::numeric_limits<double>::infinity();
    double lo = -kInf, hi = kInf;
    bool loOpen = false, hiOpen = false;

    constexpr bool contains(double v) const {
        return (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi);
    }
    std::string describe() const {
        if (lo == -kInf && hi == kInf) return "a finite number";
        if (hi == kInf) return fmt::format("a number {} {}", loOpen ? ">" : ">=", lo);
        if (lo == -kInf) return fmt::format("a number {} {}", hiOpen ? "<" : "<=", hi);
        return fmt::format("a number in {}{}, {}{}", loOpen ? "(" : "[", lo, hi,
                           hiOpen ? ")" : "]");
    }
};
inline constexpr Range kAnyNumber{};
inline constexpr Range kPositive{0, Range::kInf, true, false};
inline constexpr Range kNonNegative{0, Range::kInf, false, false};

}  // namespace lucerna
