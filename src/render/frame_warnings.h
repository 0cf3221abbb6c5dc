// What a finished frame says to its user besides the image: the warnings every front end
// (render, bench frame, the viewer) prints for a frame that is written and exits 0 like any
// other but is probably not what was meant.
#pragma once

#include <string>
#include <vector>

#include "core/frame_stats.h"

namespace lucerna {

// A frame in which every triangle was culled (outside the view, facing away) or degenerate
// shows the background alone; NaN or infinite pixel values were written as 0.
inline std::vector<std::string> frameWarnings(const FrameStats& stats) {
    std::vector<std::string> warnings;
    const size_t triangles = stats.trianglesIn + stats.trianglesCulled;
    if (stats.trianglesRasterized == 0 && triangles > 0)
        warnings.push_back("nothing was rasterized: all " + std::to_string(triangles) +
                           (triangles == 1 ? " triangle was" : " triangles were") +
                           " culled (outside the view or facing away) or degenerate; the image "
                           "shows the background only");
    if (stats.nonFiniteValues > 0)
        warnings.push_back(std::to_string(stats.nonFiniteValues) +
                           " pixel values were NaN or infinite and were written as 0");
    return warnings;
}

}  // namespace lucerna
