// Screen-space shadow techniques: the irregular z-buffer, shadow volumes and planar
// projected shadows compute, for one light, a visibility value for each pixel's visible
// surface point, not for arbitrary points. They need the camera's view first:
//
//   1. CameraSamples: one opaque raster pass from the camera (the same raster core and vertex
//      stage as the pipelines) stores, per pixel, the visible point's world position, its
//      geometric normal and its window depth, and leaves the depth in a Framebuffer
//      (renderCameraSamples).
//   2. A ScreenTechnique fills a mask per shadowed light: mask[y·width + x] ∈ [0, 1].
//   3. ScreenShadows, a ShadowProvider, answers the pipelines' visibility queries by pixel:
//      a lane whose point is its pixel's camera sample gets the mask value; any other point
//      (a transparent surface, a hidden fragment drawn before the visible one, a Gouraud
//      vertex) is answered by a fallback provider and counted.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <vector>

#include "core/parallel.h"
#include "math/transform.h"
#include "raster/framebuffer.h"
#include "raster/geometry.h"
#include "raster/rasterizer.h"
#include "scene/render_settings.h"
#include "scene/scene.h"
#include "shadows/raytraced.h"
#include "shadows/shadow_provider.h"

namespace lucerna::shadows {

// What the camera sees, per pixel, row-major (index y·width + x, row 0 at the top).
struct CameraSamples {
    int width = 0, height = 0;
    std::vector<Vec3f> position;   // world position of the visible opaque point (the raster's
                                   // interpolated point, the one the pipelines shade)
    std::vector<Vec3f> normal;     // its triangle's geometric normal, world space, unit length,
                                   // on the side facing the camera
    std::vector<float> depth;      // window depth in [0, 1]; 1 where nothing is covered
    std::vector<uint8_t> covered;  // 1 where an opaque surface is visible

    size_t pixelCount() const { return size_t(width) * size_t(height); }
    size_t memoryBytes() const;
};

// Inputs of a screen-space technique for one frame.
struct ScreenInputs {
    const Scene& scene;
    const ThreadPool& pool;
    raster::Rasterizer& rasterizer;
    Mat4f clipFromWorld;  // the camera's
    const CameraSamples& samples;
    // The camera's opaque depth is in target's depth planes; its stencil and colour are the
    // technique's to use (shadow volumes count in the stencil).
    raster::Framebuffer& target;
};

// The start of ScreenTechnique::computeMask: throws Error (naming `technique`) unless `out`
// has one value per sample and `source` is a light of the scene, then sets every value to 1
// (lit). False when there are no samples (nothing more to do).
bool beginMask(const char* technique, const ScreenInputs& frame, int source, std::span<float> out);

class ScreenTechnique {
public:
    virtual ~ScreenTechnique() = default;
    // Visibility of lucerna::Light `source` (index into Scene::lights) at every covered
    // sample: out has samples.pixelCount() values; uncovered pixels get 1.
    virtual void computeMask(const ScreenInputs& frame, int source, std::span<float> out) = 0;
    virtual const char* name() const = 0;
};

}  // namespace lucerna::shadows

namespace lucerna::shadows {

// The camera pass of the screen-space techniques: one opaque raster pass of `opaque` (the
// raster core's depth test, Less, the draws' own cull modes) into `target`, which the caller
// has sized (Framebuffer::resize) to the frame; its depth, stencil and colour are cleared here
// (depth 1, stencil 0, colour 0) and it keeps the camera's depth afterwards. The fragment
// program stores, for the visible fragment of each pixel:
//   position  b0·a + b1·b + b2·c over the draw's world vertices — the arithmetic of
//             pipelines::interpolate (scene_view.h), so it is the point the pipelines shade;
//   normal    normalize(cross(b − a, c − a)), flipped on back-facing triangles (it faces the
//             camera); depth the window depth; covered 1.
// worldPositions[drawId] holds the world positions of draw drawId's mesh vertices (the
// renderer's ObjectVertices::positions). `out` is resized to target's size. Deterministic.
// Cost: one raster pass plus 29 bytes per pixel written (CameraSamples::memoryBytes).
void renderCameraSamples(const ThreadPool& pool, raster::Rasterizer& rasterizer,
                         std::span<const raster::DrawCall> opaque,
                         std::span<const std::vector<Vec3f>> worldPositions,
                         raster::Framebuffer& target, CameraSamples& out);

// The hard-shadow light of a lucerna::Light as the screen techniques see it: directional,
// point and spot lights as shading::prepareLights prepares them (only kind, position and cone
// matter to a shadow ray); an area light as a point light at its centre.
shading::PreparedLight hardShadowLight(const Light& light);

// The frame's screen-space shadows as a ShadowProvider (`--shadows izb|volume|planar`). build()
// asks the technique for a mask per shadowed light (Light::castsShadows, at most
// ShadowOptions::maxLights, as the other providers choose them). visibility() answers a lane by
// its pixel: a lane whose point is its pixel's camera sample (within kMatchRelative of the
// scene's size) reads mask[pixel]; every other lane (a transparent surface, a fragment later
// hidden, pixel −1) is answered by a RayTracedShadows fallback to the same hard light (an area
// light's centre), built on first use, and counted. perSource(): one value per light.
class ScreenShadows final : public ShadowProvider {
public:
    static constexpr float kMatchRelative = 1e-5f;

    // Keeps references to frame.scene and frame.samples (they must outlive the shading).
    // Returns the milliseconds spent.
    double build(const ScreenInputs& frame, ScreenTechnique& technique,
                 const ShadowOptions& options);

    FloatL visibility(const Vec3L& p, const Vec3L& ng, const shading::PreparedLight& light,
                      const MaskL& active, const IntL& pixel) const override;
    bool perSource() const override { return true; }

    // The mask of light `source` (samples.pixelCount() values, row-major), or null.
    const std::vector<float>* maskOf(int source) const;
    // Lanes answered by the fallback since build().
    int64_t fallbackLanes() const { return fallbackLanes_.load(std::memory_order_relaxed); }
    size_t memoryBytes() const;  // masks + fallback BVH

private:
    const Scene* scene_ = nullptr;
    const CameraSamples* samples_ = nullptr;
    const ThreadPool* pool_ = nullptr;
    ShadowOptions options_;
    float tolerance_ = 0.0f;
    std::vector<std::vector<float>> masks_;           // per shadowed light
    std::vector<int> maskIndex_;                      // per Scene::lights entry, or −1
    std::vector<shading::PreparedLight> hardLights_;  // per Scene::lights entry
    mutable std::mutex fallbackMutex_;
    mutable std::unique_ptr<RayTracedShadows> fallback_;
    mutable std::atomic<bool> fallbackReady_{false};
    mutable std::atomic<int64_t> fallbackLanes_{0};
};

}  // namespace lucerna::shadows
