// The debug views (CLI `--view`), one table: every DebugView with its name, its category, how
// its image is encoded and what the frame must compute for it. The renderer (src/render) reads
// the table to decide which stages run; RenderSettings::validate() reads it to check a view
// against the pipeline and shading mode. Adding a view is one enumerator and one row (the
// table's order is the enum's; a static_assert checks it), plus its fragment program or resolve
// in src/render/debug_views.cpp or in the pipeline that owns its buffer.
// Cost: a constexpr array of 23 rows; a lookup is one index.
#pragma once

#include <array>
#include <cstddef>
#include <span>

#include "core/enum_names.h"

namespace lucerna {

enum class DebugView {
    Shaded,           // the lit image
    Depth,            // linear eye depth, near white to far black
    Normal,           // world-space normal, n·0.5 + 0.5
    PrimitiveId,      // a distinct colour per (object, triangle)
    Overdraw,         // fragments shaded per pixel, drawn as the pipeline draws (its order, its
                      // depth test, its depth pre-pass; then the transparent pass)
    DepthComplexity,  // fragments rasterized per pixel, every one (depth test off)
    // The illumination equation's sums one at a time, at the chosen shading frequency, with
    // textures, without fog (shown like the shaded view: exposure, tone curve, encoding):
    Ambient,   // mA ⊗ (sA + Σ att·spot·lA)
    Diffuse,   // mD ⊗ Σ att·spot·lD·max(n·l, 0)
    Specular,  // mS ⊗ Σ att·spot·f·lS·Σ^h
    Emission,  // mE
    Albedo,    // the unlit diffuse colour mD ⊗ diffuse map
    // Views of a pipeline's own buffers (display values, no tone curve); rendered by the
    // pipeline that owns them (deferred: the G-buffer; forward-plus, clustered: light lists):
    GBufferDepth,      // linear eye depth as the G-buffer stores it, like the depth view
    GBufferNormal,     // the G-buffer's world normal, n·0.5 + 0.5
    GBufferDiffuse,    // mD (textured)
    GBufferSpecular,   // mS (textured)
    GBufferShininess,  // h, shown as log2(1 + h)/log2(1 + 1024) in grey
    GBufferEmission,   // mE (textured)
    LightHeatmap,      // lights per tile (or per pixel's cluster), as a colour ramp
    // Shadow views (src/shadows; display values): the depth map of one shadowed light (its
    // first cube face for a point or area light), near white to far dark, resampled to the
    // image; the visibility in [0, 1] of one light per pixel (white lit, black shadowed). The
    // light is ShadowOptions::debugLight, or the first light that casts shadows.
    ShadowMap,
    ShadowMask,
    // The irregular z-buffer's light-space grid of one light (its first view: a cube's first
    // face with samples) seen from the light, resampled to the image: camera samples per cell
    // as a heat map (black empty, then blue → green → yellow → red → white at 16 or more).
    IzbSamples,
    // The selected technique's mask of one light against the ray-traced mask, per pixel: red
    // false shadow (technique dark, rays lit), green false light, grey agreement (lit light
    // grey, shadowed dark grey), black background. Where the light reaches nothing (outside a
    // spot's cone or the range) the two agree by definition.
    ShadowError,
    // Umbra and penumbra of one light: the same visibility as shadow-mask, coloured — fully lit
    // light grey, umbra (visibility 0) dark blue, penumbra (0 < v < 1) red at the umbra's side
    // through orange to yellow at the light's side.
    Penumbra
};

enum class DebugViewCategory {
    Color,      // lit (or material) colour: the shaded image, one term, albedo
    Pipeline,   // a pipeline's own buffer, rendered by that pipeline
    Geometric,  // one raster pass of the whole scene, the same in every pipeline
    Shadow      // a shadow technique's data (src/shadows)
};

// How the view's image is written: the settings' encoding after exposure and tone curve, or
// as linear values that are already display values (a normal is n·0.5 + 0.5 as is).
enum class ViewEncoding { Settings, Linear };

// The pipeline buffer a Pipeline view shows (it needs the pipeline that has it).
enum class ViewBuffer {
    None,
    GBuffer,    // deferred
    LightLists  // forward-plus, clustered
};

struct DebugViewInfo {
    DebugView view;
    const char* name;  // the CLI's and the scene format's
    DebugViewCategory category;
    ViewEncoding encoding;
    // What the frame computes for the view:
    bool lighting;       // the illumination model: lit vertices (Gouraud, flat), the settings'
                         // shadow technique
    bool lights;         // the prepared lights (lighting, and the shadow views' light samples)
    bool textures;       // the scene's mip chains
    bool worldVertices;  // world-space positions and normals from the vertex stage
    bool shadows;        // a shadow technique (shadows::techniqueFor chooses which)
    bool pipeline;       // rendered by the selected pipeline (else one geometric debug pass)
    bool background;     // cleared to the scene's background colour (else black)
    ViewBuffer buffer = ViewBuffer::None;
};

namespace debug_view_table {
using C = DebugViewCategory;
using E = ViewEncoding;
using V = DebugView;
// Columns: view, name, category, encoding, lighting, lights, textures, worldVertices, shadows,
// pipeline, background, buffer.
inline constexpr std::array<DebugViewInfo, 23> kRows{{
    {V::Shaded, "shaded", C::Color, E::Settings, true, true, true, true, true, true, true},
    {V::Depth, "depth", C::Geometric, E::Linear, false, false, false, false, false, false, false},
    {V::Normal, "normal", C::Geometric, E::Linear, false, false, false, true, false, false, false},
    {V::PrimitiveId, "primitive-id", C::Geometric, E::Linear, false, false, false, false, false,
     false, false},
    {V::Overdraw, "overdraw", C::Geometric, E::Linear, false, false, false, false, false, false,
     false},
    {V::DepthComplexity, "depth-complexity", C::Geometric, E::Linear, false, false, false, false,
     false, false, false},
    {V::Ambient, "ambient", C::Color, E::Settings, true, true, true, true, true, true, false},
    {V::Diffuse, "diffuse", C::Color, E::Settings, true, true, true, true, true, true, false},
    {V::Specular, "specular", C::Color, E::Settings, true, true, true, true, true, true, false},
    {V::Emission, "emission", C::Color, E::Settings, true, true, true, true, true, true, false},
    {V::Albedo, "albedo", C::Color, E::Settings, false, false, true, false, false, true, false},
    {V::GBufferDepth, "gbuffer-depth", C::Pipeline, E::Linear, true, true, true, true, true, true,
     false, ViewBuffer::GBuffer},
    {V::GBufferNormal, "gbuffer-normal", C::Pipeline, E::Linear, true, true, true, true, true, true,
     false, ViewBuffer::GBuffer},
    {V::GBufferDiffuse, "gbuffer-diffuse", C::Pipeline, E::Linear, true, true, true, true, true,
     true, false, ViewBuffer::GBuffer},
    {V::GBufferSpecular, "gbuffer-specular", C::Pipeline, E::Linear, true, true, true, true, true,
     true, false, ViewBuffer::GBuffer},
    {V::GBufferShininess, "gbuffer-shininess", C::Pipeline, E::Linear, true, true, true, true, true,
     true, false, ViewBuffer::GBuffer},
    {V::GBufferEmission, "gbuffer-emission", C::Pipeline, E::Linear, true, true, true, true, true,
     true, false, ViewBuffer::GBuffer},
    {V::LightHeatmap, "light-heatmap", C::Pipeline, E::Linear, true, true, true, true, true, true,
     false, ViewBuffer::LightLists},
    {V::ShadowMap, "shadow-map", C::Shadow, E::Linear, false, true, false, true, true, false,
     false},
    {V::ShadowMask, "shadow-mask", C::Shadow, E::Linear, false, true, false, true, true, false,
     false},
    {V::IzbSamples, "izb-samples", C::Shadow, E::Linear, false, true, false, true, true, false,
     false},
    {V::ShadowError, "shadow-error", C::Shadow, E::Linear, false, true, false, true, true, false,
     false},
    {V::Penumbra, "penumbra", C::Shadow, E::Linear, false, true, false, true, true, false, false},
}};

constexpr bool inEnumOrder() {
    for (size_t i = 0; i < kRows.size(); ++i)
        if (size_t(kRows[i].view) != i) return false;
    return size_t(DebugView::Penumbra) + 1 == kRows.size();
}
static_assert(inEnumOrder(), "one row per DebugView, in the enum's order");
}  // namespace debug_view_table

// Every view, in the enum's order.
inline constexpr const std::array<DebugViewInfo, 23>& kDebugViews = debug_view_table::kRows;

constexpr const DebugViewInfo& debugViewInfo(DebugView v) {
    return kDebugViews[size_t(v)];
}

// Views that show lit (or material) colour: tone-mapped and encoded like the shaded image.
constexpr bool isColorView(DebugView v) {
    return debugViewInfo(v).category == DebugViewCategory::Color;
}
// Views a pipeline renders from its own buffers (G-buffer channels, light heat map).
constexpr bool isPipelineView(DebugView v) {
    return debugViewInfo(v).category == DebugViewCategory::Pipeline;
}
// Views of a shadow technique's data (src/shadows).
constexpr bool isShadowView(DebugView v) {
    return debugViewInfo(v).category == DebugViewCategory::Shadow;
}

// Views whose image carries a colour key of its palette (render/legend.h), unless
// RenderSettings::legend is off.
constexpr bool hasLegend(DebugView v) {
    switch (v) {
        case DebugView::Overdraw:
        case DebugView::LightHeatmap:
        case DebugView::ShadowMask:
        case DebugView::IzbSamples:
        case DebugView::ShadowError:
        case DebugView::Penumbra:
            return true;
        default:
            return false;
    }
}

// The views' names in the idiom of core/enum_names.h (toString, parseEnum<DebugView>), taken
// from the table.
inline constexpr auto kDebugViewNames = [] {
    std::array<EnumName<DebugView>, kDebugViews.size()> names{};
    for (size_t i = 0; i < names.size(); ++i) names[i] = {kDebugViews[i].view, kDebugViews[i].name};
    return names;
}();
constexpr EnumInfo<DebugView> enumInfo(DebugView) {
    return {"view", kDebugViewNames};
}

}  // namespace lucerna
