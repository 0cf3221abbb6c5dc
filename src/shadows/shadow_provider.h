// What a pipeline asks of a shadow technique: the visibility of one prepared light
// for a pack of surface points. Header-only, so the pipelines (src/pipelines) call it without
// linking the techniques; shadows::Shadows (shadows.h) builds the frame's provider — a
// ShadowMaps (shadow_map.h), a RayTracedShadows (raytraced.h) or the screen-space
// ScreenShadows (screen_shadows.h) — before the pipeline runs, and the renderer (src/render)
// hands a pointer to it in ShadingContext::shadows (null: no shadows, no callback at all).
//
// Contract of visibility(p, ng, light, active, pixel):
//   p      world positions, one per lane (world units);
//   ng     the geometric normal of each lane's triangle, any length, either side (the technique
//          turns it towards the light): the normal offsets and slope biases use it;
//   light  a PreparedLight of this frame; light.source is the index of its lucerna::Light;
//   active lanes to compute; the others (and non-finite points, zero normals) return 1;
//   pixel  each lane's row-major pixel index y·width + x in the frame, −1 where unknown (the
//          vertex stage, helper lanes): the screen-space techniques (screen_shadows.h) answer
//          by pixel; the others ignore it.
// Returns visibility in [0, 1] per lane: 1 lit, 0 in shadow. One virtual call per pack and light
// source (not per pixel): a pack is 16 fragments.
//
// From a G-buffer pipeline (deferred, Forward+): for each pack of pixels and each light k,
//     FloatL v = provider->casts(light.source) ? provider->visibility(p, ng, light, mask, px)
//                                              : 1;
// or pass a PackShadow (below) as the Shadow callback of shading::shade.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "raster/block.h"
#include "shading/illumination.h"
#include "simd/simd.h"

namespace lucerna::shadows {

using simd::FloatL;
using simd::IntL;
using simd::MaskL;
using Vec3L = shading::Vec3T<FloatL>;

class ShadowProvider {
public:
    virtual ~ShadowProvider() = default;

    virtual FloatL visibility(const Vec3L& p, const Vec3L& ng, const shading::PreparedLight& light,
                              const MaskL& active, const IntL& pixel) const = 0;
    // True when visibility depends on light.source only (a shadow map per lucerna::Light: every
    // sample of an area light gets the PCSS value); false when each prepared light (each area
    // sample) is traced on its own.
    virtual bool perSource() const = 0;

    // Whether light `source` (index into Scene::lights) is shadowed this frame.
    bool casts(int source) const {
        return source >= 0 && size_t(source) < casts_.size() && casts_[size_t(source)] != 0;
    }

protected:
    std::vector<uint8_t> casts_;  // per Scene::lights entry
};

// The row-major pixel indices y·width + x of a raster block's 16 lanes (raster/block.h's lane
// layout) whose top-left pixel is (x, y); −1 for lanes outside a width × height frame.
inline IntL blockPixels(int x, int y, int width, int height) {
    return IntL([&](auto i) {
        const int px = x + raster::laneX(int(i)), py = y + raster::laneY(int(i));
        return px < width && py < height ? py * width + px : -1;
    });
}

// The illumination kernel's Shadow callback (shading::shade's last argument) for one pack and
// one span of prepared lights: shadow(k) is the visibility of lights[k] for the pack's lanes.
// Consecutive prepared lights of the same source (an area light's samples) reuse one lookup
// when the provider is perSource().
struct PackShadow {
    const ShadowProvider* provider = nullptr;
    std::span<const shading::PreparedLight> lights;
    const Vec3L* position = nullptr;
    const Vec3L* normal = nullptr;  // geometric
    MaskL active;
    IntL pixel{-1};  // the lanes' pixel indices (see visibility); −1: unknown
    mutable int lastSource = -1;
    mutable FloatL last{1.0f};

    FloatL operator()(int k) const {
        const shading::PreparedLight& light = lights[size_t(k)];
        if (!provider->casts(light.source)) return FloatL(1.0f);
        if (provider->perSource() && light.source == lastSource) return last;
        last = provider->visibility(*position, *normal, light, active, pixel);
        lastSource = light.source;
        return last;
    }
};

}  // namespace lucerna::shadows
