// Order statistics of timing samples (benchmarks, the viewer's frame history).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace lucerna {

// The p-th percentile (p in [0, 100]) by linear interpolation between the nearest ranks; 0 for
// no samples. percentile(v, 50) is the median (the mean of the middle two for an even count).
inline double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * double(v.size() - 1);
    const size_t lo = size_t(std::floor(rank));
    const size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (rank - double(lo)) * (v[hi] - v[lo]);
}

inline double median(std::vector<double> v) {
    return percentile(std::move(v), 50);
}

}  // namespace lucerna
