// How to render a frame: everything that is not the scene. Scene files may set defaults in
// their [render] table; the CLI overrides them.
#pragma once

#include <optional>
#include <string>

#include "core/enum_names.h"
#include "core/image.h"
#include "scene/debug_view.h"
#include "scene/fog.h"

namespace lucerna {

// Shadow technique (CLI `--shadows`): none, shadow maps (src/shadows/shadow_map.h,
// with PCF and PCSS for area lights) or Embree shadow rays (src/shadows/raytraced.h, the
// ground truth); the screen-space techniques (src/shadows/screen_shadows.h), which shadow the
// camera's visible pixels: the irregular z-buffer (irregular_zbuffer.h), shadow volumes and
// planar projected shadows.
enum class ShadowTechnique { None, Map, RayTraced, Izb, Volume, Planar };
inline constexpr EnumName<ShadowTechnique> kShadowTechniqueNames[] = {
    {ShadowTechnique::None, "none"},           {ShadowTechnique::Map, "map"},
    {ShadowTechnique::RayTraced, "raytraced"}, {ShadowTechnique::Izb, "izb"},
    {ShadowTechnique::Volume, "volume"},       {ShadowTechnique::Planar, "planar"}};
constexpr EnumInfo<ShadowTechnique> enumInfo(ShadowTechnique) {
    return {"shadow technique", kShadowTechniqueNames};
}

// Techniques that compute a mask over the camera's pixels (per-pixel shading only).
inline bool isScreenShadow(ShadowTechnique t) {
    return t == ShadowTechnique::Izb || t == ShadowTechnique::Volume ||
           t == ShadowTechnique::Planar;
}

// Area lights' shadow maps: PCSS (Fernando 2005) from one map at the centre, one hard cube map
// per light sample averaged per point (soft shadows from several maps), or one hard map.
enum class SoftShadows { Pcss, MultiMap, Hard };
inline constexpr EnumName<SoftShadows> kSoftShadowsNames[] = {
    {SoftShadows::Pcss, "pcss"}, {SoftShadows::MultiMap, "multimap"}, {SoftShadows::Hard, "hard"}};
constexpr EnumInfo<SoftShadows> enumInfo(SoftShadows) {
    return {"soft shadow method", kSoftShadowsNames};
}

// Parameters of the shadow techniques; units in brackets. Ranges: settings_schema.h.
struct ShadowOptions {
    int mapSize = 2048;         // texels per side of each map (cube maps: per face), 16..16384
    int pcf = 1;                // PCF kernel side in texels (odd, 1..31); 1: one tap, hard
    float constantBias = 0.5f;  // depth bias [texels of the map at the receiver]
    float slopeBias = 1.0f;     // depth bias × tan(angle between normal and light) [texels]
    float normalBias = 1.0f;    // receiver moved along its geometric normal [texels]
    // Area lights' maps; MultiMap: one hard cube map of multiMapSize² texels per face from each
    // of the light's samples (the points the lighting uses), averaged per point.
    SoftShadows softShadows = SoftShadows::Pcss;
    int multiMapSize = 512;
    // Directional maps: fitted across the light to the visible part of the scene (false: to
    // the whole scene's bounds).
    bool fitToView = true;
    int areaSamples = 0;  // > 0: samples per area light (lighting and shadow rays)
    int maxLights = 16;   // shadowed lights at most (the first that cast shadows)
    int debugLight = -1;  // shadow views: index into Scene::lights; −1: first shadowed
    int izbGrid = 0;      // irregular z-buffer: cells per side of a light view's grid,
                          // 16..16384; 0: matched to the view's sample count (≈ 1 per cell)
};

// Texture filtering (src/shading/texture_sampler.h): nearest texel, bilinear on level 0, or
// trilinear across the mip chain with the level of detail from the 2×2 quad's derivatives.
enum class TextureFilter { Nearest, Bilinear, Trilinear };
inline constexpr EnumName<TextureFilter> kTextureFilterNames[] = {
    {TextureFilter::Nearest, "nearest"},
    {TextureFilter::Bilinear, "bilinear"},
    {TextureFilter::Trilinear, "trilinear"}};
constexpr EnumInfo<TextureFilter> enumInfo(TextureFilter) {
    return {"texture filter", kTextureFilterNames};
}

// Shading frequency (how often the illumination model is evaluated).
enum class ShadingMode {
    Flat,     // once per triangle: at the point FlatPoint names
    Gouraud,  // at the vertices, colours interpolated
    Phong     // per pixel, normals interpolated and renormalised
};
inline constexpr EnumName<ShadingMode> kShadingModeNames[] = {
    {ShadingMode::Flat, "flat"}, {ShadingMode::Gouraud, "gouraud"}, {ShadingMode::Phong, "phong"}};
constexpr EnumInfo<ShadingMode> enumInfo(ShadingMode) {
    return {"shading mode", kShadingModeNames};
}

// The specular term's Σ: Phong's reflected vector or Blinn's halfway vector.
enum class SpecularModel { Phong, Blinn };
inline constexpr EnumName<SpecularModel> kSpecularModelNames[] = {{SpecularModel::Phong, "phong"},
                                                                  {SpecularModel::Blinn, "blinn"}};
constexpr EnumInfo<SpecularModel> enumInfo(SpecularModel) {
    return {"specular model", kSpecularModelNames};
}

// Where flat shading evaluates the illumination model once per triangle.
enum class FlatPoint {
    Centroid,   // the centroid, with the triangle's geometric normal
    LastVertex  // OpenGL's provoking vertex (GL 2.1 §2.14.7, GL_TRIANGLES): the triangle's third
                // vertex, with that vertex's normal
};
inline constexpr EnumName<FlatPoint> kFlatPointNames[] = {{FlatPoint::Centroid, "centroid"},
                                                          {FlatPoint::LastVertex, "last-vertex"}};
constexpr EnumInfo<FlatPoint> enumInfo(FlatPoint) {
    return {"flat point", kFlatPointNames};
}

// Named bundles of settings (CLI `--preset`), applied before any explicit option.
//   none    the defaults
//   opengl  what OpenGL 2.1's fixed-function pipeline computes
//           (docs/techniques/opengl-preset.md): the forward pipeline, Gouraud shading, Blinn
//           specular, flat shading at the last vertex, lit colours clamped per vertex, fog per
//           fragment by eye-plane distance, linear encoding, clamp tone curve at exposure 0.
//           Lights, materials and fog come from the scene.
enum class Preset { None, OpenGL };
inline constexpr EnumName<Preset> kPresetNames[] = {{Preset::None, "none"},
                                                    {Preset::OpenGL, "opengl"}};
constexpr EnumInfo<Preset> enumInfo(Preset) {
    return {"preset", kPresetNames};
}

// The many-light pipelines (src/pipelines): they feed the same illumination model and
// differ in which points and which lights they give it.
enum class PipelineKind {
    Forward,      // each object shaded as drawn, with the lights that reach its bounds
    Deferred,     // G-buffer, then each light over the pixels of its screen-space volume
    ForwardPlus,  // depth pre-pass, lights culled per 16×16 tile, then forward shading
    Clustered     // lights assigned to tiles × exponential depth slices
};
inline constexpr EnumName<PipelineKind> kPipelineNames[] = {
    {PipelineKind::Forward, "forward"},
    {PipelineKind::Deferred, "deferred"},
    {PipelineKind::ForwardPlus, "forward-plus"},
    {PipelineKind::Clustered, "clustered"}};
constexpr EnumInfo<PipelineKind> enumInfo(PipelineKind) {
    return {"pipeline", kPipelineNames};
}

// How the frame is computed (CLI `--method`): the raster pipelines (`--pipeline` picks one), or
// one of the ray-traced global methods of src/global — Whitted's recursive ray tracing (the
// reflected and refracted rays added to the local model), Cook's distributed ray tracing (soft
// shadows, glossy rays, depth of field, antialiasing by sampling) and Kajiya's path tracing
// (the physically based reference).
enum class RenderMethod { Raster, Whitted, Distributed, Path };
inline constexpr EnumName<RenderMethod> kRenderMethodNames[] = {
    {RenderMethod::Raster, "raster"},
    {RenderMethod::Whitted, "whitted"},
    {RenderMethod::Distributed, "distributed"},
    {RenderMethod::Path, "path"}};
constexpr EnumInfo<RenderMethod> enumInfo(RenderMethod) {
    return {"render method", kRenderMethodNames};
}

// The ray-traced methods' pixel filter (src/global/pixel_sampler.h): each sample's offset from
// the pixel centre is drawn with the filter's density, so a sample counts for its own pixel only.
//   box       uniform over the pixel (radius 0.5)
//   tent      the triangle filter of radius 1 pixel
//   gaussian  exp(−x²/(2σ²)) with σ = 0.5 pixel, cut off at 1.5 pixels
enum class PixelFilter { Box, Tent, Gaussian };
inline constexpr EnumName<PixelFilter> kPixelFilterNames[] = {
    {PixelFilter::Box, "box"}, {PixelFilter::Tent, "tent"}, {PixelFilter::Gaussian, "gaussian"}};
constexpr EnumInfo<PixelFilter> enumInfo(PixelFilter) {
    return {"pixel filter", kPixelFilterNames};
}

// Parameters of the ray-traced methods. Ranges: settings_schema.h.
struct TraceOptions {
    // Samples per pixel; unset: the method's own default (defaultSamples).
    std::optional<int> spp;
    int maxDepth = 6;      // Whitted, distributed: reflected/refracted generations; path: bounces
    bool fresnel = false;  // Whitted, distributed: Schlick's reflectance on dielectrics
    PixelFilter filter = PixelFilter::Box;
    float cutoff = 1e-3f;  // a ray whose weight (max channel) falls below this is not traced
    int seed = 0;          // with the pixel and the sample, seeds the sample sequence

    // Whitted 1 (the pixel centre), distributed 16, path 64.
    static int defaultSamples(RenderMethod m) {
        return m == RenderMethod::Whitted ? 1 : m == RenderMethod::Distributed ? 16 : 64;
    }
    int samples(RenderMethod m) const { return spp ? *spp : defaultSamples(m); }
    bool operator==(const TraceOptions&) const = default;
};

// The tone curve applied to the shaded view's linear colour after exposure
// (src/shading/tonemap.h): saturate, Reinhard per channel, or Narkowicz's ACES fit.
enum class ToneMap { Clamp, Reinhard, Aces };
inline constexpr EnumName<ToneMap> kToneMapNames[] = {
    {ToneMap::Clamp, "clamp"}, {ToneMap::Reinhard, "reinhard"}, {ToneMap::Aces, "aces"}};
constexpr EnumInfo<ToneMap> enumInfo(ToneMap) {
    return {"tone map", kToneMapNames};
}

// The scene fog's parameters a frame may override (CLI `--fog`, `--fog-start`, ...; a scene
// file's [render.fog]; a saved view's settings.fog): each unset one keeps the scene's.
struct FogOverrides {
    std::optional<Fog::Mode> mode;
    std::optional<Fog::Distance> distance;
    std::optional<Color3f> color;
    std::optional<float> start, end, density;
    // `scene` with the set fields replaced.
    Fog appliedTo(Fog scene) const {
        if (mode) scene.mode = *mode;
        if (distance) scene.distance = *distance;
        if (color) scene.color = *color;
        if (start) scene.start = *start;
        if (end) scene.end = *end;
        if (density) scene.density = *density;
        return scene;
    }
    bool operator==(const FogOverrides&) const = default;
};

struct RenderSettings {
    int width = 1280;
    int height = 720;
    int threads = 0;  // 0: all hardware threads
    DebugView view = DebugView::Shaded;
    // The palette-coded debug views (hasLegend) draw their colour key into the image
    // (render/legend.h); false leaves it out, for comparing images by machine.
    bool legend = true;
    ShadingMode shading = ShadingMode::Phong;
    SpecularModel specular = SpecularModel::Blinn;
    ToneMap toneMap = ToneMap::Clamp;
    TextureFilter textureFilter = TextureFilter::Trilinear;
    FlatPoint flatPoint = FlatPoint::Centroid;
    // Gouraud, flat: saturate each lit vertex (or face) colour to [0, 1] before interpolation,
    // as OpenGL clamps after lighting (GL 2.1 §2.14.6). Off: HDR colours reach the tone curve.
    bool clampVertexColors = false;
    // Gouraud: the fog factor per vertex, interpolated (DESIGN §4); false: per fragment from the
    // interpolated eye distance, GL 2.1 §3.10's reference (what Mesa computes). Phong and flat
    // always evaluate fog per fragment.
    bool vertexFog = true;
    // Saturate the lit colour to [0, 1] before fog blends it, as OpenGL does (its colour sum is
    // clamped before fog: GL 2.1 §2.14.6, §3.10). Off: fog blends the HDR colour and the tone
    // curve maps the result, so a highlight brighter than 1 stays brighter under fog.
    bool clampBeforeFog = false;
    float exposure = 0.0f;  // EV stops: colours are scaled by 2^exposure
    FogOverrides fog;       // over the scene's fog
    Encoding encoding = Encoding::Srgb;
    int camera = -1;  // index into Scene::cameras; -1: the scene's active camera

    ShadowTechnique shadows = ShadowTechnique::None;
    ShadowOptions shadowOptions;

    RenderMethod method = RenderMethod::Raster;
    TraceOptions trace;

    PipelineKind pipeline = PipelineKind::Forward;
    // Pipelines with a depth pre-pass (Forward+, clustered, forward's depthPrepass): false, the
    // shading pass shades the fragments the pre-pass kept per pixel; true, it rasterizes the
    // objects again with depth test EQUAL, as a GPU does (the same image, slower).
    bool rasterizeTwice = false;
    struct ForwardOptions {
        bool cullLightsPerObject = true;  // only the lights whose range touches the object
        bool sortFrontToBack = false;     // opaque objects nearest first (less overdraw)
        bool depthPrepass = false;        // depth first, then shade with depth EQUAL
    } forward;

    // Largest accepted side, so an absurd size fails before any allocation.
    static constexpr int kMaxDimension = 16384;
    // Throws Error for a field outside its range (settings_schema.h) and for combinations no
    // technique renders: a pipeline other than forward with flat or Gouraud shading (only
    // forward lights vertices), a view its pipeline lacks, screen-space shadows without
    // per-pixel shading, an even PCF kernel, an IZB grid of 1..15 cells.
    void validate() const;
};

// Sets the fields `preset` bundles (see Preset) and leaves the others (size, view, threads,
// camera, texture filter) as they are. Preset::None changes nothing.
void applyPreset(Preset preset, RenderSettings& settings);

}  // namespace lucerna
