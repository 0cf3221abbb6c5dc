#include "scene/render_settings.h"

#include <cmath>

#include "core/error.h"

namespace lucerna {

void RenderSettings::validate() const {
    if (width <= 0 || height <= 0)
        fail("image size {}x{}: width and height must be positive", width, height);
    if (width > kMaxDimension || height > kMaxDimension)
        fail("image size {}x{}: each side must be at most {}", width, height, kMaxDimension);
    if (threads < 0) fail("threads must be >= 0 (0: all hardware threads), got {}", threads);
    if (!std::isfinite(exposure) || exposure < -64 || exposure > 64)
        fail("exposure must be in -64..64 stops, got {}", exposure);
}

namespace {

constexpr std::pair<DebugView, const char*> kViewNames[] = {
    {DebugView::Shaded, "shaded"},
    {DebugView::Depth, "depth"},
    {DebugView::Normal, "normal"},
    {DebugView::PrimitiveId, "primitive-id"},
    {DebugView::Overdraw, "overdraw"},
};
constexpr std::pair<ShadingMode, const char*> kShadingNames[] = {
    {ShadingMode::Flat, "flat"}, {ShadingMode::Gouraud, "gouraud"}, {ShadingMode::Phong, "phong"}};
constexpr std::pair<SpecularModel, const char*> kSpecularNames[] = {
    {SpecularModel::Phong, "phong"}, {SpecularModel::Blinn, "blinn"}};
constexpr std::pair<ToneMap, const char*> kToneMapNames[] = {
    {ToneMap::Clamp, "clamp"}, {ToneMap::Reinhard, "reinhard"}, {ToneMap::Aces, "aces"}};

template <class E, size_t N>
const char* nameOf(const std::pair<E, const char*> (&names)[N], E value) {
    for (const auto& [v, n] : names)
        if (v == value) return n;
    return "?";
}

template <class E, size_t N>
E parseName(const std::pair<E, const char*> (&names)[N], const std::string& name,
            const char* what) {
    std::string valid;
    for (const auto& [v, n] : names) {
        if (name == n) return v;
        valid += valid.empty() ? n : std::string(", ") + n;
    }
    fail("unknown {} '{}', expected one of: {}", what, name, valid);
}

}  // namespace

const char* toString(DebugView view) { return nameOf(kViewNames, view); }
DebugView parseDebugView(const std::string& name) { return parseName(kViewNames, name, "view"); }
const char* toString(ShadingMode mode) { return nameOf(kShadingNames, mode); }
ShadingMode parseShadingMode(const std::string& name) {
    return parseName(kShadingNames, name, "shading mode");
}
const char* toString(SpecularModel model) { return nameOf(kSpecularNames, model); }
SpecularModel parseSpecularModel(const std::string& name) {
    return parseName(kSpecularNames, name, "specular model");
}

const char* toString(ToneMap op) { return nameOf(kToneMapNames, op); }
ToneMap parseToneMap(const std::string& name) { return parseName(kToneMapNames, name, "tone map"); }

}  // namespace lucerna
