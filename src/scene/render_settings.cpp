#include "scene/render_settings.h"

#include "core/error.h"

namespace lucerna {

void RenderSettings::validate() const {
    if (width <= 0 || height <= 0)
        fail("image size {}x{}: width and height must be positive", width, height);
    if (width > kMaxDimension || height > kMaxDimension)
        fail("image size {}x{}: each side must be at most {}", width, height, kMaxDimension);
    if (threads < 0) fail("threads must be >= 0 (0: all hardware threads), got {}", threads);
}

namespace {
constexpr std::pair<DebugView, const char*> kViewNames[] = {
    {DebugView::Shaded, "shaded"},
    {DebugView::Depth, "depth"},
    {DebugView::Normal, "normal"},
    {DebugView::PrimitiveId, "primitive-id"},
    {DebugView::Overdraw, "overdraw"},
};
}  // namespace

const char* toString(DebugView view) {
    for (const auto& [v, n] : kViewNames)
        if (v == view) return n;
    return "?";
}

DebugView parseDebugView(const std::string& name) {
    std::string valid;
    for (const auto& [v, n] : kViewNames) {
        if (name == n) return v;
        valid += valid.empty() ? n : std::string(", ") + n;
    }
    fail("unknown view '{}', expected one of: {}", name, valid);
}

}  // namespace lucerna
