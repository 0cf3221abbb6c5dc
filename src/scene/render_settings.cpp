#include "scene/render_settings.h"

#include <cmath>
#include <type_traits>

#include "core/error.h"
#include "scene/settings_schema.h"

namespace lucerna {

namespace {

// Throws Error when a number of `spec` lies outside its range (non-finite floats included).
template <class T>
void checkRange(const SettingSpec& spec, const T& value) {
    if constexpr (IsOptional<T>::value) {
        if (value) checkRange(spec, *value);
    } else if constexpr (std::is_same_v<T, Color3f>) {
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(value[c]) || !spec.range.contains(double(value[c])))
                fail("{} ({}): expected {} per channel, got [{}, {}, {}]", spec.key, spec.flag,
                     spec.range.describe(), value.x, value.y, value.z);
    } else if constexpr (std::is_same_v<T, int>) {
        if (!spec.range.contains(double(value)))
            fail("{} ({}): expected an integer in [{}, {}], got {}", spec.key, spec.flag,
                 spec.range.lo, spec.range.hi, value);
    } else if constexpr (std::is_same_v<T, float>) {
        if (!std::isfinite(value) || !spec.range.contains(double(value)))
            fail("{} ({}): expected {}, got {}", spec.key, spec.flag, spec.range.describe(), value);
    }
}

}  // namespace

void RenderSettings::validate() const {
    visitSettings(*this,
                  [](const SettingSpec& spec, const auto& value) { checkRange(spec, value); });
    const DebugViewInfo& viewInfo = debugViewInfo(view);
    if (method != RenderMethod::Raster && view != DebugView::Shaded)
        fail("view {} is a raster view: use --method raster, or --view shaded with --method {}",
             toString(view), toString(method));
    if (pipeline != PipelineKind::Forward && shading != ShadingMode::Phong && viewInfo.pipeline)
        fail(
            "pipeline {} shades per pixel: use shading phong (flat and Gouraud shading light "
            "vertices, which only the forward pipeline does), got shading {}",
            toString(pipeline), toString(shading));
    if (viewInfo.buffer == ViewBuffer::GBuffer && pipeline != PipelineKind::Deferred)
        fail("view {} shows the G-buffer: it needs pipeline deferred, got {}", toString(view),
             toString(pipeline));
    if (viewInfo.buffer == ViewBuffer::LightLists && pipeline != PipelineKind::ForwardPlus &&
        pipeline != PipelineKind::Clustered)
        fail(
            "view {} shows tile or cluster light lists: it needs pipeline forward-plus or "
            "clustered, got {}",
            toString(view), toString(pipeline));
    const ShadowOptions& so = shadowOptions;
    if (so.pcf % 2 == 0)
        fail("shadow_options.pcf (--pcf): the PCF kernel side must be odd, got {}", so.pcf);
    if (so.izbGrid != 0 && so.izbGrid < 16)
        fail(
            "shadow_options.izb_grid (--izb-grid): irregular z-buffer grid must be 0 (matched "
            "to the samples) or in 16..16384 cells per side, got {}",
            so.izbGrid);
    if (isScreenShadow(shadows) && shading != ShadingMode::Phong)
        fail(
            "--shadows {} shadows the camera's pixels, so it needs per-pixel shading: use "
            "--shading phong (flat and Gouraud shading light vertices or faces), got {}",
            toString(shadows), toString(shading));
}

void applyPreset(Preset preset, RenderSettings& settings) {
    switch (preset) {
        case Preset::None:
            return;
        case Preset::OpenGL:
            // OpenGL 2.1 fixed function (docs/techniques/opengl-preset.md): GL_SMOOTH is GL's
            // default shade model; the halfway vector (§2.14.1); the provoking vertex of
            // GL_FLAT (§2.14.7); colours clamped after lighting and before fog (§2.14.6); fog per
            // fragment from |z_eye| (§3.10); no sRGB, no tone curve beyond the framebuffer's clamp.
            settings.pipeline = PipelineKind::Forward;  // the one that lights vertices
            settings.shading = ShadingMode::Gouraud;
            settings.specular = SpecularModel::Blinn;
            settings.flatPoint = FlatPoint::LastVertex;
            settings.clampVertexColors = true;
            settings.vertexFog = false;
            settings.clampBeforeFog = true;
            settings.fog.distance = Fog::Distance::Plane;
            settings.encoding = Encoding::Linear;
            settings.toneMap = ToneMap::Clamp;
            settings.exposure = 0.0f;
            return;
    }
}

}  // namespace lucerna
