// The debug views the renderer draws itself (DESIGN §3 step 6, STYLE principle 12): the
// geometric views (depth, normal, primitive id, overdraw, depth complexity), drawn in one raster
// pass of the whole scene, the same in every pipeline; the shadow views (shadow mask, penumbra,
// shadow error: a raster pass; shadow map, izb-samples: resampled from the technique's data); and
// the resolve that turns their frame buffer into display values. The colour views are the
// pipelines' (src/pipelines), the pipeline-buffer views the owning pipeline's; the table of all
// views is scene/debug_view.h. CLI: `--view NAME`.
// Each view is one function (its fragment program, its per-pixel display value), chosen once per
// frame. Cost: one raster pass with a trivial fragment program (shadow mask: one visibility
// query per light sample and pack), then one pass over the pixels (the depth view first reads
// the depth buffer for its range).
#pragma once

#include <cstdint>
#include <span>

#include "core/parallel.h"
#include "pipelines/pipelines.h"
#include "pipelines/scene_view.h"
#include "raster/framebuffer.h"
#include "raster/rasterizer.h"
#include "render/renderer.h"
#include "scene/debug_view.h"
#include "shadows/shadows.h"

namespace lucerna {

// What a debug view reads.
struct DebugViewInputs {
    DebugView view;
    pipelines::SceneView scene;
    std::span<const raster::DrawCall> draws;         // every draw, opaque
    std::span<const shading::PreparedLight> lights;  // the frame's prepared lights
    const shadows::Shadows& shadows;                 // built for the view (techniqueFor)
    int shadowLight = -1;                            // Shadows::viewLight
    const Camera& camera;
    int width = 0, height = 0;  // the frame's
    // The overdraw view: the blended draws (far to near) and how the pipeline draws the opaque.
    std::span<const raster::DrawCall> transparentDraws = {};
    pipelines::OpaqueShading opaqueShading = {};
};

// The raster pass of a geometric or shadow view into `fb` (cleared); none for the views that
// are resampled from data (shadow-map, izb-samples: zero stats).
raster::RasterStats drawDebugView(const ThreadPool& pool, raster::Rasterizer& rasterizer,
                                  const DebugViewInputs& in, raster::Framebuffer& fb);

// Resolves a frame buffer that holds display values (every view but the colour views) into
// frame.image: the view's per-pixel display value (depth normalised over the covered pixels,
// the shadow map's depths, the IZB's counts as a heat map, the overdraw palette (overdraw and
// depth complexity); the others as
// they are), non-finite channels set to 0, and frame.rgba8 encoded with frame.encoding when
// frame.wantRgba8 (sized by the caller). Returns the number of non-finite channels.
size_t resolveDebugView(const ThreadPool& pool, const DebugViewInputs& in,
                        const raster::Framebuffer& fb, Frame& frame);

// Encodes `count` pixels of frame.image's row y from x0 into frame.rgba8 (Frame::wantRgba8).
void encodeRgba8Row(Frame& frame, int y, int x0, int count);

// The colour of the overdraw and depth-complexity views for a fragment count (0: black, 1: blue, 2:
// green, 3: yellow, 4: orange, 5: red, 6: magenta, 7: grey, 8 or more: white).
Vec3f overdrawColor(int count);

// The penumbra view's colour for a light's visibility v in [0, 1] (what its fragment program
// writes): fully lit (v ≥ 1) light grey, umbra (v ≤ 0) dark blue, penumbra (0 < v < 1) (1, v, 0),
// red at the umbra's side through orange to yellow at the light's side.
inline constexpr Vec3f kPenumbraLitColor{0.8f, 0.8f, 0.8f};
inline constexpr Vec3f kPenumbraUmbraColor{0.1f, 0.1f, 0.35f};
Vec3f penumbraColor(float visibility);

// The shadow-error view's colours: the technique's mask against the ray-traced one, each
// thresholded at visibility 0.5.
inline constexpr Vec3f kFalseShadowColor{1, 0, 0};  // technique shadowed, rays lit
inline constexpr Vec3f kFalseLightColor{0, 1, 0};   // technique lit, rays shadowed
inline constexpr Vec3f kAgreeLitColor{0.75f, 0.75f, 0.75f};
inline constexpr Vec3f kAgreeShadowedColor{0.3f, 0.3f, 0.3f};

// The izb-samples palette: 0 black, then blue (1) → green (4) → yellow (8) → red (12) →
// white (16 or more), linear in between.
Vec3f izbHeat(uint32_t count);

}  // namespace lucerna
