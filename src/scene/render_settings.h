// How to render a frame: everything that is not the scene. Scene files may set defaults in
// their [render] table; the CLI overrides them.
#pragma once

#include <optional>
#include <string>

#include "core/image.h"
#include "scene/fog.h"

namespace lucerna {

enum class DebugView {
    Shaded,       // the lit image
    Depth,        // linear eye depth, near white to far black
    Normal,       // world-space normal, n·0.5 + 0.5
    PrimitiveId,  // a distinct colour per (object, triangle)
    Overdraw      // how many fragments covered each pixel (before the depth test)
};

// Shading frequency (how often the illumination model is evaluated).
enum class ShadingMode {
    Flat,     // once per triangle: at its centroid with its geometric normal
    Gouraud,  // at the vertices, colours interpolated
    Phong     // per pixel, normals interpolated and renormalised
};

// The specular term's Σ: Phong's reflected vector or Blinn's halfway vector.
enum class SpecularModel { Phong, Blinn };

// The tone curve applied to the shaded view's linear colour after exposure
// (src/shading/tonemap.h): saturate, Reinhard per channel, or Narkowicz's ACES fit.
enum class ToneMap { Clamp, Reinhard, Aces };

struct RenderSettings {
    int width = 1280;
    int height = 720;
    int threads = 0;  // 0: all hardware threads
    DebugView view = DebugView::Shaded;
    ShadingMode shading = ShadingMode::Phong;
    SpecularModel specular = SpecularModel::Blinn;
    ToneMap toneMap = ToneMap::Clamp;
    float exposure = 0.0f;                   // EV stops: colours are scaled by 2^exposure
    std::optional<Fog::Distance> fogDistance;  // overrides the scene fog's distance
    Encoding encoding = Encoding::Srgb;
    int camera = -1;  // index into Scene::cameras; -1: the scene's active camera

    // Largest accepted side, so an absurd size fails before any allocation.
    static constexpr int kMaxDimension = 16384;
    // Throws Error for a zero, negative or absurd size.
    void validate() const;
};

// Names used by the CLI and the scene format ("depth", "normal", ...; "flat", "gouraud",
// "phong"; "phong", "blinn"). The parse functions throw Error listing the valid names.
const char* toString(DebugView view);
DebugView parseDebugView(const std::string& name);
const char* toString(ShadingMode mode);
ShadingMode parseShadingMode(const std::string& name);
const char* toString(SpecularModel model);
SpecularModel parseSpecularModel(const std::string& name);
const char* toString(ToneMap op);
ToneMap parseToneMap(const std::string& name);

}  // namespace lucerna
