// Shadow mapping (the lecture's "Stíny" chapter, four steps):
//   1. render the scene's depth from the light with the raster core (a depth-only pass,
//      raster::DepthOnlyProgram, into a map of ShadowOptions::mapSize² texels);
//   2. render the camera view; for each shaded point
//   3. transform it into the light's space (its map texel and its depth from the light);
//   4. compare: lit when its depth is not behind the map's depth there.
// Sources: L. Williams, "Casting Curved Shadows on Curved Surfaces", SIGGRAPH 1978 (the
// algorithm); W. Reeves, D. Salesin, R. Cook, "Rendering Antialiased Shadows with Depth Maps",
// SIGGRAPH 1987 (percentage-closer filtering); R. Fernando, "Percentage-Closer Soft Shadows",
// SIGGRAPH 2005 sketch (PCSS: blocker search, penumbra w_p = w_light·(d_r − d_b)/d_b, PCF of
// that width); normal-offset bias after D. Holbert, "Saying Goodbye to Shadow Acne" (GDC 2011).
//
// Light views:
//   directional  orthographic; across the light, fitted to the visible part of the scene (the
//                scene's bounds ∩ the camera's view volume: the only receivers that matter),
//                along it to the whole scene (every caster between the light and them), so a
//                camera that sees part of a large scene gets its texels where it looks
//                (ShadowOptions::fitToView; without a camera, or with it off, the scene's
//                bounds);
//   spot         perspective from the light along its axis, fov = 2·(outer or cutoff angle)+2°;
//                a spot wider than 85° uses a cube map;
//   point        a six-face cube map (90° faces ±X, ±Y, ±Z), mapSize² texels per face;
//   area         a cube map from the light's centre; with ShadowOptions::soft, PCSS with the
//                light's size w (rectangle: halfWidth + halfHeight, disk: 2·radius). With
//                ShadowOptions::multiMap instead: soft shadows from several shadow maps, one
//                hard cube map (multiMapSize² per face) from each of the light's samples, the
//                same points the lighting sums over; each sample's light is shadowed by its own
//                map, so a point's visibility is the average over the light's area that the
//                ray-traced soft shadow computes, up to each map's aliasing and bias (the
//                umbra and penumbra are exact in the limit of many samples and texels). Cost: 6
//                depth passes per sample (16 samples: 96 passes of the scene).
// Near and far planes come from the scene's bounds (far: the farthest corner, near: the nearest
// point of the bounds or 1/1000 of far). Maps store linear depth from the light in world units
// (the distance along the view axis), +inf where nothing was drawn, so biases and PCSS work in
// world units. Memory: 4 bytes per texel — 16 MiB per 2048² map, 96 MiB per cube map, plus the
// raster scratch (21 bytes per texel of one face, reused for every light).
//
// Bias (in texels of the map at the receiver's depth, tw = the world size of one texel there):
//   normal offset  the receiver moves tw·normalBias along its geometric normal (turned towards
//                  the light) before it is projected;
//   depth          the receiver's depth is reduced by tw·(constantBias + slopeBias·tanθ·(1+r)),
//                  θ the angle between the normal and the light, tanθ clamped to 10, r the PCF
//                  radius in texels (the kernel compares against texels up to r away).
// Acne: none on planes at up to 84° from the light at the defaults (tests/shadow_map_test.cpp).
// Peter-panning: the shadow starts within about (normalBias + constantBias) texels of a
// contact; the test measures it in pixels. Other artifacts: aliasing (jagged edges of about a
// texel's footprint, which PCF blurs), cube-face seams (PCF taps clamp at a face's border), PCSS
// banding (fixed 6×6 search and 8×8 filter taps) and overly wide blocker averages where several
// blockers overlap (the usual PCSS approximation).
//
// Cost: one depth pass per view (6 for cube maps) plus a parallel copy that linearises the
// depth; lookups are 1 (hard), K² (PCF) or 36 + 64 (PCSS) gathers per point and light.
// CLI: `--shadows map`, `--shadow-map-size N`, `--pcf K`, `--shadow-bias C,S,N`, `--soft-shadows
// pcss|multimap|hard`.
#pragma once

#include <cstddef>
#include <vector>

#include "core/aligned.h"
#include "core/parallel.h"
#include "raster/framebuffer.h"
#include "raster/geometry.h"
#include "raster/rasterizer.h"
#include "raster/vertex_transform.h"
#include "scene/render_settings.h"
#include "scene/scene.h"
#include "shadows/shadow_provider.h"

namespace lucerna::shadows {

// One depth image from the light.
struct LightView {
    Mat4f viewFromWorld;  // the light's eye space, looking down −z
    Mat4f clipFromWorld;  // projection · viewFromWorld (OpenGL clip space)
    bool perspective = false;
    float zNear = 0.0f, zFar = 1.0f;  // world units along the view axis
    // World size of one texel: perspective, per unit of depth (2·tan(fov/2)/size); orthographic,
    // the larger of the two sides' texel sizes.
    float texelScale = 1.0f;
    int size = 0;  // texels per side
    // size², row-major, row 0 at the top: linear depth, +inf if empty (every texel written by
    // renderView, so resizing need not clear it)
    UninitVector<float> depth;
};

// All maps of one light.
struct ShadowMap {
    enum class Kind { Orthographic, Perspective, Cube };
    Kind kind = Kind::Orthographic;
    int source = -1;               // index into Scene::lights
    Vec3f position{0, 0, 0};       // perspective and cube: the light's position (area: centre)
    Vec3f towardsLight{0, 1, 0};   // orthographic: the unit vector towards the light
    float lightSize = 0.0f;        // PCSS light width in world units; 0: hard shadows
    std::vector<LightView> views;  // 1, or 6 cube faces in the order +X, −X, +Y, −Y, +Z, −Z

    size_t memoryBytes() const;
};

// Visibility of points from one light's maps, generic in the lane type F (float or FloatL):
// p world positions, ng geometric normals (any length, either side), active lanes; returns 1
// for inactive lanes, non-surfaces and points outside the light's views. Instantiated for
// float and simd::FloatL in shadow_map.cpp.
template <class F>
F shadowMapVisibility(const ShadowMap& map, const ShadowOptions& options,
                      const shading::Vec3T<F>& p, const shading::Vec3T<F>& ng,
                      const simd::Mask<F>& active);

// The frame's shadow maps: one ShadowMap per light that casts shadows (Light::castsShadows), at
// most ShadowOptions::maxLights, built by build(); the raster scratch is kept between frames.
class ShadowMaps final : public ShadowProvider {
public:
    // Renders the depth maps of the scene's lights. Returns the milliseconds spent.
    // clipFromWorld: the camera's, to fit directional maps to the visible part (null: the
    // scene's bounds).
    double build(const Scene& scene, const ShadowOptions& options, const ThreadPool& pool,
                 const Mat4f* clipFromWorld = nullptr);

    FloatL visibility(const Vec3L& p, const Vec3L& ng, const shading::PreparedLight& light,
                      const MaskL& active, const IntL& pixel) const override;
    // False when an area light has multi-map shadows: each of its samples has its own map.
    bool perSource() const override { return !multiMaps_; }

    // The map of light `source`, or null when it has none.
    const ShadowMap* mapOf(int source) const;
    const std::vector<ShadowMap>& maps() const { return maps_; }
    const ShadowOptions& options() const { return options_; }
    size_t memoryBytes() const;  // maps + raster scratch

private:
    void renderView(const Scene& scene, LightView& view, const ThreadPool& pool);

    ShadowOptions options_;
    std::vector<ShadowMap> maps_;
    std::vector<int> mapIndex_;  // per Scene::lights entry: index into maps_, or −1
    // Multi-map area lights: per Scene::lights entry the number of sample maps, which follow
    // mapIndex_ in maps_ (0: one map for the light); their positions identify each sample's.
    std::vector<int> sampleMaps_;
    bool multiMaps_ = false;
    raster::Rasterizer rasterizer_;
    raster::Framebuffer scratch_;
    std::vector<raster::ClipVertices> clip_;
    std::vector<raster::DrawCall> draws_;
};

}  // namespace lucerna::shadows
