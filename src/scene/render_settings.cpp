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
    const DebugViewInfo& viewInfo = debugViewInfo(view);
    if (pipeline != PipelineKind::Forward && shading != ShadingMode::Phong && viewInfo.pipeline)
        fail("pipeline {} shades per pixel: use shading phong (flat and Gouraud shading light "
             "vertices, which only the forward pipeline does), got shading {}",
             toString(pipeline), toString(shading));
    if (viewInfo.buffer == ViewBuffer::GBuffer && pipeline != PipelineKind::Deferred)
        fail("view {} shows the G-buffer: it needs pipeline deferred, got {}", toString(view),
             toString(pipeline));
    if (viewInfo.buffer == ViewBuffer::LightLists && pipeline != PipelineKind::ForwardPlus &&
        pipeline != PipelineKind::Clustered)
        fail("view {} shows tile or cluster light lists: it needs pipeline forward-plus or "
             "clustered, got {}",
             toString(view), toString(pipeline));
    const ShadowOptions& so = shadowOptions;
    if (so.mapSize < 16 || so.mapSize > kMaxDimension)
        fail("shadow map size must be in 16..{}, got {}", kMaxDimension, so.mapSize);
    if (so.multiMapSize < 16 || so.multiMapSize > kMaxDimension)
        fail("multi-map shadow map size must be in 16..{}, got {}", kMaxDimension,
             so.multiMapSize);
    if (so.pcf < 1 || so.pcf > 31 || so.pcf % 2 == 0)
        fail("PCF kernel must be odd and in 1..31, got {}", so.pcf);
    for (float b : {so.constantBias, so.slopeBias, so.normalBias})
        if (!std::isfinite(b) || b < 0 || b > 1000)
            fail("shadow biases must be in 0..1000 texels, got {}", b);
    if (so.areaSamples < 0 || so.areaSamples > 4096)
        fail("area samples must be in 0..4096 (0: each light's own), got {}", so.areaSamples);
    if (so.maxLights < 0) fail("shadowed lights must be >= 0, got {}", so.maxLights);
    if (so.izbGrid != 0 && (so.izbGrid < 16 || so.izbGrid > 16384))
        fail("irregular z-buffer grid must be 0 (matched to the samples) or in 16..16384 cells "
             "per side, got {}",
             so.izbGrid);
    if (isScreenShadow(shadows) && shading != ShadingMode::Phong)
        fail("--shadows {} shadows the camera's pixels, so it needs per-pixel shading: use "
             "--shading phong (flat and Gouraud shading light vertices or faces), got {}",
             toString(shadows), toString(shading));
}

namespace {

constexpr std::pair<ShadingMode, const char*> kShadingNames[] = {
    {ShadingMode::Flat, "flat"}, {ShadingMode::Gouraud, "gouraud"}, {ShadingMode::Phong, "phong"}};
constexpr std::pair<SpecularModel, const char*> kSpecularNames[] = {
    {SpecularModel::Phong, "phong"}, {SpecularModel::Blinn, "blinn"}};
constexpr std::pair<ToneMap, const char*> kToneMapNames[] = {
    {ToneMap::Clamp, "clamp"}, {ToneMap::Reinhard, "reinhard"}, {ToneMap::Aces, "aces"}};
constexpr std::pair<FlatPoint, const char*> kFlatPointNames[] = {
    {FlatPoint::Centroid, "centroid"}, {FlatPoint::LastVertex, "last-vertex"}};
constexpr std::pair<Preset, const char*> kPresetNames[] = {
    {Preset::None, "none"}, {Preset::OpenGL, "opengl"}};
constexpr std::pair<TextureFilter, const char*> kFilterNames[] = {
    {TextureFilter::Nearest, "nearest"},
    {TextureFilter::Bilinear, "bilinear"},
    {TextureFilter::Trilinear, "trilinear"}};

constexpr std::pair<ShadowTechnique, const char*> kShadowNames[] = {
    {ShadowTechnique::None, "none"},
    {ShadowTechnique::Map, "map"},
    {ShadowTechnique::RayTraced, "raytraced"},
    {ShadowTechnique::Izb, "izb"},
    {ShadowTechnique::Volume, "volume"},
    {ShadowTechnique::Planar, "planar"}};

constexpr std::pair<PipelineKind, const char*> kPipelineNames[] = {
    {PipelineKind::Forward, "forward"},
    {PipelineKind::Deferred, "deferred"},
    {PipelineKind::ForwardPlus, "forward-plus"},
    {PipelineKind::Clustered, "clustered"}};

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
const char* toString(FlatPoint point) { return nameOf(kFlatPointNames, point); }
FlatPoint parseFlatPoint(const std::string& name) {
    return parseName(kFlatPointNames, name, "flat point");
}
const char* toString(Preset preset) { return nameOf(kPresetNames, preset); }
Preset parsePreset(const std::string& name) { return parseName(kPresetNames, name, "preset"); }

void applyPreset(Preset preset, RenderSettings& settings) {
    switch (preset) {
        case Preset::None:
            return;
        case Preset::OpenGL:
            // OpenGL 2.1 fixed function (docs/techniques/opengl-preset.md): GL_SMOOTH is GL's
            // default shade model; the halfway vector (§2.14.1); the provoking vertex of
            // GL_FLAT (§2.14.7); colours clamped after lighting (§2.14.6); fog per fragment
            // from |z_eye| (§3.10); no sRGB, no tone curve beyond the framebuffer's clamp.
            settings.pipeline = PipelineKind::Forward;  // the one that lights vertices
            settings.shading = ShadingMode::Gouraud;
            settings.specular = SpecularModel::Blinn;
            settings.flatPoint = FlatPoint::LastVertex;
            settings.clampVertexColors = true;
            settings.vertexFog = false;
            settings.fogDistance = Fog::Distance::Plane;
            settings.encoding = Encoding::Linear;
            settings.toneMap = ToneMap::Clamp;
            settings.exposure = 0.0f;
            return;
    }
}

const char* toString(TextureFilter filter) { return nameOf(kFilterNames, filter); }
TextureFilter parseTextureFilter(const std::string& name) {
    return parseName(kFilterNames, name, "texture filter");
}

const char* toString(ShadowTechnique technique) { return nameOf(kShadowNames, technique); }
ShadowTechnique parseShadowTechnique(const std::string& name) {
    return parseName(kShadowNames, name, "shadow technique");
}
const char* toString(PipelineKind kind) { return nameOf(kPipelineNames, kind); }
PipelineKind parsePipeline(const std::string& name) {
    return parseName(kPipelineNames, name, "pipeline");
}

}  // namespace lucerna
