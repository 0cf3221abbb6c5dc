// How to render a frame: everything that is not the scene. Scene files may set defaults in
// their [render] table; the CLI overrides them.
#pragma once

#include <string>

#include "core/image.h"

namespace lucerna {

enum class DebugView {
    Shaded,       // the lit image
    Depth,        // linear eye depth, near white to far black
    Normal,       // world-space normal, n·0.5 + 0.5
    PrimitiveId,  // a distinct colour per (object, triangle)
    Overdraw      // how many fragments covered each pixel (before the depth test)
};

struct RenderSettings {
    int width = 1280;
    int height = 720;
    int threads = 0;  // 0: all hardware threads
    DebugView view = DebugView::Shaded;
    Encoding encoding = Encoding::Srgb;
    int camera = -1;  // index into Scene::cameras; -1: the scene's active camera

    // Largest accepted side, so an absurd size fails before any allocation.
    static constexpr int kMaxDimension = 16384;
    // Throws Error for a zero, negative or absurd size.
    void validate() const;
};

// Names used by the CLI and the scene format ("depth", "normal", ...).
const char* toString(DebugView view);
// Throws Error listing the valid names.
DebugView parseDebugView(const std::string& name);

}  // namespace lucerna
