// How to render a frame: everything that is not the scene. Scene files may set defaults in
// their [render] table; the CLI overrides them.
#pragma once

#include <optional>
#include <string>

#include "core/image.h"
#include "scene/debug_view.h"
#include "scene/fog.h"

namespace lucerna {

// Shadow technique (issue 4, CLI `--shadows`): none, shadow maps (src/shadows/shadow_map.h,
// with PCF and PCSS for area lights) or Embree shadow rays (src/shadows/raytraced.h, the
// ground truth); the screen-space techniques (src/shadows/screen_shadows.h), which shadow the
// camera's visible pixels: the irregular z-buffer (irregular_zbuffer.h), shadow volumes and
// planar projected shadows.
enum class ShadowTechnique { None, Map, RayTraced, Izb, Volume, Planar };

// Techniques that compute a mask over the camera's pixels (per-pixel shading only).
inline bool isScreenShadow(ShadowTechnique t) {
    return t == ShadowTechnique::Izb || t == ShadowTechnique::Volume ||
           t == ShadowTechnique::Planar;
}

// Parameters of the shadow techniques; units in brackets.
struct ShadowOptions {
    int mapSize = 2048;         // texels per side of each map (cube maps: per face), 16..16384
    int pcf = 1;                // PCF kernel side in texels (odd, 1..31); 1: one tap, hard
    float constantBias = 0.5f;  // depth bias [texels of the map at the receiver]
    float slopeBias = 1.0f;     // depth bias × tan(angle between normal and light) [texels]
    float normalBias = 1.0f;    // receiver moved along its geometric normal [texels]
    bool soft = true;           // area lights: PCSS (maps); false: hard map from the centre
    // Area lights, instead of PCSS: one hard cube map of multiMapSize² texels per face from each
    // of the light's samples (the points the lighting uses), averaged per point — soft shadows
    // from several shadow maps over the light's area. --soft-shadows multimap.
    bool multiMap = false;
    int multiMapSize = 512;
    // Directional maps: fitted across the light to the visible part of the scene (false: to
    // the whole scene's bounds).
    bool fitToView = true;
    int areaSamples = 0;        // > 0: samples per area light (lighting and shadow rays)
    int maxLights = 16;         // shadowed lights at most (the first that cast shadows)
    int debugLight = -1;        // shadow views: index into Scene::lights; −1: first shadowed
    int izbGrid = 0;            // irregular z-buffer: cells per side of a light view's grid,
                                // 16..16384; 0: matched to the view's sample count (≈ 1 per cell)
};

// Texture filtering (src/shading/texture_sampler.h): nearest texel, bilinear on level 0, or
// trilinear across the mip chain with the level of detail from the 2×2 quad's derivatives.
enum class TextureFilter { Nearest, Bilinear, Trilinear };

// Shading frequency (how often the illumination model is evaluated).
enum class ShadingMode {
    Flat,     // once per triangle: at the point FlatPoint names
    Gouraud,  // at the vertices, colours interpolated
    Phong     // per pixel, normals interpolated and renormalised
};

// The specular term's Σ: Phong's reflected vector or Blinn's halfway vector.
enum class SpecularModel { Phong, Blinn };

// Where flat shading evaluates the illumination model once per triangle.
enum class FlatPoint {
    Centroid,   // the centroid, with the triangle's geometric normal
    LastVertex  // OpenGL's provoking vertex (GL 2.1 §2.14.7, GL_TRIANGLES): the triangle's third
                // vertex, with that vertex's normal
};

// Named bundles of settings (CLI `--preset`), applied before any explicit option.
//   none    the defaults
//   opengl  what OpenGL 2.1's fixed-function pipeline computes
//           (docs/techniques/opengl-preset.md): the forward pipeline, Gouraud shading, Blinn
//           specular, flat shading at the last vertex, lit colours clamped per vertex, fog per
//           fragment by eye-plane distance, linear encoding, clamp tone curve at exposure 0.
//           Lights, materials and fog come from the scene.
enum class Preset { None, OpenGL };

// The many-light pipelines (src/pipelines, issue 5): they feed the same illumination model and
// differ in which points and which lights they give it.
enum class PipelineKind {
    Forward,      // each object shaded as drawn, with the lights that reach its bounds
    Deferred,     // G-buffer, then each light over the pixels of its screen-space volume
    ForwardPlus,  // depth pre-pass, lights culled per 16×16 tile, then forward shading
    Clustered     // lights assigned to tiles × exponential depth slices
};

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
    TextureFilter textureFilter = TextureFilter::Trilinear;
    FlatPoint flatPoint = FlatPoint::Centroid;
    // Gouraud, flat: saturate each lit vertex (or face) colour to [0, 1] before interpolation,
    // as OpenGL clamps after lighting (GL 2.1 §2.14.6). Off: HDR colours reach the tone curve.
    bool clampVertexColors = false;
    // Gouraud: the fog factor per vertex, interpolated (DESIGN §4); false: per fragment from the
    // interpolated eye distance, GL 2.1 §3.10's reference (what Mesa computes). Phong and flat
    // always evaluate fog per fragment.
    bool vertexFog = true;
    float exposure = 0.0f;                   // EV stops: colours are scaled by 2^exposure
    std::optional<Fog::Distance> fogDistance;  // overrides the scene fog's distance
    Encoding encoding = Encoding::Srgb;
    int camera = -1;  // index into Scene::cameras; -1: the scene's active camera

    ShadowTechnique shadows = ShadowTechnique::None;
    ShadowOptions shadowOptions;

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
    // Throws Error for a zero, negative or absurd size, and for a pipeline other than forward
    // with flat or Gouraud shading (only forward lights vertices).
    void validate() const;
};

// Names used by the CLI and the scene format ("depth", "normal", ...; "flat", "gouraud",
// "phong"; "phong", "blinn"). The parse functions throw Error listing the valid names.
const char* toString(ShadingMode mode);
ShadingMode parseShadingMode(const std::string& name);
const char* toString(SpecularModel model);
SpecularModel parseSpecularModel(const std::string& name);
const char* toString(ToneMap op);
ToneMap parseToneMap(const std::string& name);
const char* toString(FlatPoint point);  // "centroid", "last-vertex"
FlatPoint parseFlatPoint(const std::string& name);
const char* toString(PipelineKind kind);  // "forward", "deferred", "forward-plus", "clustered"
PipelineKind parsePipeline(const std::string& name);
const char* toString(Preset preset);    // "none", "opengl"
Preset parsePreset(const std::string& name);
// Sets the fields `preset` bundles (see Preset) and leaves the others (size, view, threads,
// camera, texture filter) as they are. Preset::None changes nothing.
void applyPreset(Preset preset, RenderSettings& settings);
const char* toString(TextureFilter filter);
TextureFilter parseTextureFilter(const std::string& name);
const char* toString(ShadowTechnique technique);  // "none", "map", "raytraced", "izb", ...
ShadowTechnique parseShadowTechnique(const std::string& name);

}  // namespace lucerna
