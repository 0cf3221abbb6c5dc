// Every render setting, declared once: its key in scene files and saved views, its command-line
// flag, its help text, its range and how the viewer shows it. The front ends are generated from
// this list, so they cannot disagree:
//   - the CLI's flags and --help (apps/cli/settings_options.cpp),
//   - a scene file's [render] table and a saved view's "settings" object, read and written
//     (io/settings_reader.h, io/settings_json.cpp),
//   - the viewer's plain controls (apps/viewer/controls.cpp),
//   - the statistics echo (`render --stats json`),
//   - the range checks of RenderSettings::validate(), which adds only the rules that relate
//     fields to each other.
// Enum values are named next to each enum (core/enum_names.h); help texts list them.
//
// Adding a setting: a member of RenderSettings (or one of its groups) and one line below. A key
// with a dot lives in a group: "shadow_options.pcf" is `pcf` in a saved view's
// "shadow_options" object and in a scene file's [render.shadow_options] table.
#pragma once

#include <concepts>
#include <limits>
#include <optional>
#include <string_view>
#include <type_traits>
#include <utility>

#include "core/range.h"
#include "scene/render_settings.h"

namespace lucerna {

// How the viewer draws a number's slider.
enum class UiScale {
    Linear,
    Logarithmic,
    PowerOfTwo,  // integers: a slider over the exponent
    Odd          // integers: odd values only (kernel sides)
};

struct SettingSpec {
    const char* key;   // scene files and saved views; a dot separates the group
    const char* flag;  // the command line's option ("--pcf")
    const char* help;  // one phrase; the CLI appends the range or the names and the default
    Range range{};     // numbers (and integers: whole numbers within it)
    // The viewer's control: its range (0, 0: `range`) and scale; ui = false leaves the setting
    // to the viewer's own widgets (the size follows the window, the camera is the fly camera).
    double uiLo = 0, uiHi = 0;
    UiScale scale = UiScale::Linear;
    bool ui = true;
    const char* negation = nullptr;  // booleans: the flag that sets false ("--no-" + flag)
    // Optional settings: what leaving it unset means, for help texts (null: "the scene's").
    const char* unset = nullptr;
    // Viewer: the control is shown only where the setting has an effect.
    bool (*applies)(const RenderSettings&) = nullptr;

    std::string_view group() const {
        const std::string_view k(key);
        const size_t dot = k.find('.');
        return dot == std::string_view::npos ? std::string_view() : k.substr(0, dot);
    }
    std::string_view name() const {  // the key within its group
        const std::string_view k(key);
        const size_t dot = k.find('.');
        return dot == std::string_view::npos ? k : k.substr(dot + 1);
    }
};

// The types a setting may have.
template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

// Calls visit(spec, member) for every setting, in the order help texts, files and panels list
// them; `settings` may be const (writers) or not (readers).
template <class Settings, class Visit>
requires std::same_as<std::remove_const_t<Settings>, RenderSettings>
void visitSettings(Settings& s, Visit&& visit) {
    constexpr double kSide = RenderSettings::kMaxDimension;
    constexpr double kInt = std::numeric_limits<int>::max();
    using R = const RenderSettings&;
    auto& o = s.shadowOptions;  // const where `s` is
    auto shadowMaps = [](R r) { return r.shadows == ShadowTechnique::Map; };

    // The image.
    visit(SettingSpec{.key = "width",
                      .flag = "--width",
                      .help = "image width in pixels",
                      .range = {1, kSide},
                      .ui = false},
          s.width);
    visit(SettingSpec{.key = "height",
                      .flag = "--height",
                      .help = "image height in pixels",
                      .range = {1, kSide},
                      .ui = false},
          s.height);
    visit(SettingSpec{.key = "camera",
                      .flag = "--camera",
                      .help = "index of the scene camera (-1: the scene's active camera)",
                      .range = {-1, kInt},
                      .ui = false},
          s.camera);
    visit(SettingSpec{.key = "threads",
                      .flag = "--threads",
                      .help = "worker threads (0: all hardware threads)",
                      .range = {0, 1024},
                      .uiLo = 0,
                      .uiHi = 64},
          s.threads);

    // How the frame is computed.
    auto traced = [](R r) { return r.method != RenderMethod::Raster; };
    visit(SettingSpec{.key = "method",
                      .flag = "--method",
                      .help = "the raster pipelines, or a ray-traced global method: Whitted's "
                              "recursive rays, distributed ray tracing, the path-traced reference"},
          s.method);
    visit(SettingSpec{.key = "trace.spp",
                      .flag = "--spp",
                      .help = "ray-traced methods: samples per pixel (unset: whitted 1, "
                              "distributed 16, path 64)",
                      .range = {1, 1 << 20},
                      .ui = false,
                      .unset = "the method's"},
          s.trace.spp);
    visit(SettingSpec{.key = "trace.max_depth",
                      .flag = "--max-depth",
                      .help = "ray-traced methods: reflected and refracted generations (path: "
                              "bounces) at most",
                      .range = {0, 64},
                      .uiLo = 0,
                      .uiHi = 16,
                      .applies = traced},
          s.trace.maxDepth);
    visit(SettingSpec{.key = "trace.fresnel",
                      .flag = "--fresnel",
                      .help = "whitted, distributed: Schlick's Fresnel reflectance on refracting "
                              "surfaces (off: the material's reflectivity and opacity as they are)",
                      .applies =
                          [](R r) {
                              return r.method == RenderMethod::Whitted ||
                                     r.method == RenderMethod::Distributed;
                          }},
          s.trace.fresnel);
    visit(SettingSpec{.key = "trace.filter",
                      .flag = "--filter",
                      .help = "ray-traced methods: the pixel filter the samples are drawn from",
                      .applies = traced},
          s.trace.filter);
    visit(SettingSpec{.key = "trace.cutoff",
                      .flag = "--ray-cutoff",
                      .help = "whitted, distributed: rays whose weight falls below this are not "
                              "traced",
                      .range = {0, 1},
                      .uiLo = 0,
                      .uiHi = 0.1,
                      .applies = traced},
          s.trace.cutoff);
    visit(SettingSpec{.key = "trace.seed",
                      .flag = "--seed",
                      .help = "ray-traced methods: seed of the sample sequences",
                      .range = {0, kInt},
                      .ui = false},
          s.trace.seed);

    // How the frame is shaded.
    visit(SettingSpec{.key = "pipeline",
                      .flag = "--pipeline",
                      .help = "the many-light pipeline that feeds the illumination model"},
          s.pipeline);
    visit(SettingSpec{.key = "shading",
                      .flag = "--shading",
                      .help = "shading frequency: per triangle, per vertex or per pixel"},
          s.shading);
    visit(SettingSpec{.key = "specular",
                      .flag = "--specular",
                      .help = "the specular term's vector: Phong's reflected or Blinn's halfway"},
          s.specular);
    visit(SettingSpec{.key = "flat_point",
                      .flag = "--flat-point",
                      .help = "where flat shading lights each triangle (last-vertex: OpenGL's "
                              "provoking vertex)",
                      .applies = [](R r) { return r.shading == ShadingMode::Flat; }},
          s.flatPoint);
    visit(SettingSpec{.key = "clamp_vertex_colors",
                      .flag = "--clamp-vertex-colors",
                      .help = "flat and Gouraud shading: saturate lit vertex colours before "
                              "interpolation, as OpenGL does",
                      .applies = [](R r) { return r.shading != ShadingMode::Phong; }},
          s.clampVertexColors);
    visit(SettingSpec{.key = "vertex_fog",
                      .flag = "--vertex-fog",
                      .help = "Gouraud shading: the fog factor per vertex, interpolated (off: "
                              "per fragment, as Mesa computes it)",
                      .applies = [](R r) { return r.shading == ShadingMode::Gouraud; }},
          s.vertexFog);
    visit(SettingSpec{.key = "clamp_before_fog",
                      .flag = "--clamp-before-fog",
                      .help = "saturate the lit colour before fog blends it, as OpenGL does (off: "
                              "fog blends the HDR colour)"},
          s.clampBeforeFog);
    visit(SettingSpec{.key = "view",
                      .flag = "--view",
                      .help = "what the image shows: the lit image, one term of the "
                              "illumination model, or a debug view"},
          s.view);
    visit(SettingSpec{.key = "legend",
                      .flag = "--legend",
                      .help = "draw the colour key (title, palette bar, numbers) into the "
                              "palette-coded debug views",
                      .applies = [](R r) { return hasLegend(r.view); }},
          s.legend);
    visit(SettingSpec{.key = "texture_filter",
                      .flag = "--texture-filter",
                      .help = "texture filtering (trilinear: mipmapped)"},
          s.textureFilter);
    visit(
        SettingSpec{
            .key = "tonemap", .flag = "--tonemap", .help = "tone curve applied after the exposure"},
        s.toneMap);
    visit(SettingSpec{.key = "exposure",
                      .flag = "--exposure",
                      .help = "exposure in EV stops (colours times 2^stops)",
                      .range = {-64, 64},
                      .uiLo = -8,
                      .uiHi = 8},
          s.exposure);
    visit(
        SettingSpec{
            .key = "encoding", .flag = "--encoding", .help = "output encoding of the colour views"},
        s.encoding);

    // Pipelines.
    visit(
        SettingSpec{.key = "rasterize_twice",
                    .flag = "--rasterize-twice",
                    .help = "with a depth pre-pass (forward-plus, clustered, forward "
                            "--depth-prepass): rasterize again with depth EQUAL to shade, "
                            "instead of shading the fragments the pre-pass kept",
                    .applies =
                        [](R r) {
                            return r.pipeline == PipelineKind::ForwardPlus ||
                                   r.pipeline == PipelineKind::Clustered ||
                                   (r.pipeline == PipelineKind::Forward && r.forward.depthPrepass);
                        }},
        s.rasterizeTwice);
    auto forward = [](R r) { return r.pipeline == PipelineKind::Forward; };
    visit(SettingSpec{.key = "forward.cull_lights_per_object",
                      .flag = "--cull-lights-per-object",
                      .help = "forward: each object evaluates only the lights whose range "
                              "touches it (--all-lights: every fragment every light)",
                      .negation = "--all-lights",
                      .applies = forward},
          s.forward.cullLightsPerObject);
    visit(SettingSpec{.key = "forward.sort_front_to_back",
                      .flag = "--front-to-back",
                      .help = "forward: draw opaque objects nearest first",
                      .applies = forward},
          s.forward.sortFrontToBack);
    visit(SettingSpec{.key = "forward.depth_prepass",
                      .flag = "--depth-prepass",
                      .help = "forward: a depth pass first, then shade the visible fragments",
                      .applies = forward},
          s.forward.depthPrepass);

    // Shadows.
    visit(SettingSpec{.key = "shadows", .flag = "--shadows", .help = "shadow technique"},
          s.shadows);
    visit(SettingSpec{.key = "shadow_options.map_size",
                      .flag = "--shadow-map-size",
                      .help = "shadow map texels per side (cube maps: per face)",
                      .range = {16, kSide},
                      .uiLo = 64,
                      .uiHi = 8192,
                      .scale = UiScale::PowerOfTwo,
                      .applies = shadowMaps},
          o.mapSize);
    visit(SettingSpec{.key = "shadow_options.pcf",
                      .flag = "--pcf",
                      .help = "shadow map PCF kernel side in texels, odd (1: one tap, hard)",
                      .range = {1, 31},
                      .uiLo = 1,
                      .uiHi = 15,
                      .scale = UiScale::Odd,
                      .applies = shadowMaps},
          o.pcf);
    visit(SettingSpec{.key = "shadow_options.constant_bias",
                      .flag = "--shadow-constant-bias",
                      .help = "shadow map depth bias in texels at the receiver",
                      .range = {0, 1000},
                      .uiLo = 0,
                      .uiHi = 8,
                      .applies = shadowMaps},
          o.constantBias);
    visit(SettingSpec{.key = "shadow_options.slope_bias",
                      .flag = "--shadow-slope-bias",
                      .help = "shadow map depth bias in texels per unit of the receiver's "
                              "tan(angle to the light)",
                      .range = {0, 1000},
                      .uiLo = 0,
                      .uiHi = 8,
                      .applies = shadowMaps},
          o.slopeBias);
    visit(SettingSpec{.key = "shadow_options.normal_bias",
                      .flag = "--shadow-normal-bias",
                      .help = "shadow maps: the receiver moved along its geometric normal, in "
                              "texels",
                      .range = {0, 1000},
                      .uiLo = 0,
                      .uiHi = 8,
                      .applies = shadowMaps},
          o.normalBias);
    visit(SettingSpec{.key = "shadow_options.soft_shadows",
                      .flag = "--soft-shadows",
                      .help = "area lights' shadow maps: PCSS from one map, one hard map per "
                              "light sample averaged, or one hard map from the centre",
                      .applies = shadowMaps},
          o.softShadows);
    visit(SettingSpec{.key = "shadow_options.multi_map_size",
                      .flag = "--multi-map-size",
                      .help = "texels per cube face of each multimap sample map",
                      .range = {16, kSide},
                      .uiLo = 32,
                      .uiHi = 2048,
                      .scale = UiScale::PowerOfTwo,
                      .applies =
                          [](R r) {
                              return r.shadows == ShadowTechnique::Map &&
                                     r.shadowOptions.softShadows == SoftShadows::MultiMap;
                          }},
          o.multiMapSize);
    visit(SettingSpec{.key = "shadow_options.fit_to_view",
                      .flag = "--fit-to-view",
                      .help = "directional shadow maps fitted to the visible part of the scene "
                              "(off: to the whole scene)",
                      .applies = shadowMaps},
          o.fitToView);
    visit(SettingSpec{.key = "shadow_options.area_samples",
                      .flag = "--area-samples",
                      .help = "samples per area light, for lighting and shadows (0: each "
                              "light's own)",
                      .range = {0, 4096},
                      .uiLo = 0,
                      .uiHi = 64},
          o.areaSamples);
    visit(SettingSpec{.key = "shadow_options.max_lights",
                      .flag = "--max-shadowed-lights",
                      .help = "lights that cast shadows at most (the first ones)",
                      .range = {0, kInt},
                      .uiLo = 0,
                      .uiHi = 64},
          o.maxLights);
    visit(SettingSpec{.key = "shadow_options.debug_light",
                      .flag = "--shadow-light",
                      .help = "index of the light the shadow views show (-1: the first "
                              "shadowed one)",
                      .range = {-1, kInt},
                      .ui = false},
          o.debugLight);
    visit(SettingSpec{.key = "shadow_options.izb_grid",
                      .flag = "--izb-grid",
                      .help = "irregular z-buffer cells per side of a light view's grid, "
                              "16..16384 (0: matched to the sample count)",
                      .range = {0, kSide},
                      .ui = false},
          o.izbGrid);

    // Fog, over the scene's (unset: the scene's value).
    visit(SettingSpec{.key = "fog.mode", .flag = "--fog", .help = "fog mode", .ui = false},
          s.fog.mode);
    visit(SettingSpec{.key = "fog.distance",
                      .flag = "--fog-distance",
                      .help = "fog distance: eye-plane depth or radial distance from the eye",
                      .ui = false},
          s.fog.distance);
    visit(SettingSpec{.key = "fog.color",
                      .flag = "--fog-color",
                      .help = "fog colour, linear R,G,B (or one grey value)",
                      .range = kNonNegative,
                      .ui = false},
          s.fog.color);
    visit(SettingSpec{.key = "fog.start",
                      .flag = "--fog-start",
                      .help = "linear fog: distance where the fog begins",
                      .range = kNonNegative,
                      .ui = false},
          s.fog.start);
    visit(SettingSpec{.key = "fog.end",
                      .flag = "--fog-end",
                      .help = "linear fog: distance where the fog is complete",
                      .range = kNonNegative,
                      .ui = false},
          s.fog.end);
    visit(SettingSpec{.key = "fog.density",
                      .flag = "--fog-density",
                      .help = "exp and exp2 fog: density per unit of distance",
                      .range = kNonNegative,
                      .ui = false},
          s.fog.density);
}

// The number of settings (for tests and tables).
inline int settingCount() {
    int n = 0;
    const RenderSettings s;
    visitSettings(s, [&](const SettingSpec&, const auto&) { ++n; });
    return n;
}

}  // namespace lucerna
