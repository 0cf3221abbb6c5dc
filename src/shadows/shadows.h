// The shadow techniques as one closed set (DESIGN §2, like pipelines::Pipelines): the frame's
// technique is chosen from the settings and the debug view (techniqueFor), built once per frame
// by Shadows::build, and handed to the lighting as a ShadowProvider (provider()). One object of
// each technique lives here, so each keeps its data between frames:
//   map        ShadowMaps (shadow_map.h): depth maps with PCF and PCSS;
//   raytraced  RayTracedShadows (raytraced.h): Embree shadow rays, the ground truth;
//   izb, volume, planar  the screen-space techniques (screen_shadows.h): the camera's samples
//              (CameraSamples and its depth target), the technique's mask per light, and
//              ScreenShadows answering by pixel.
// The three screen techniques are concrete members, not a pointer to their base: the set is
// closed, the volume and planar techniques keep their per-mesh caches (edge adjacency, planes)
// whichever technique ran last, and the izb-samples view and the memory statistics read the
// irregular z-buffer's grid from the member itself (no cast from ScreenTechnique).
// Adding a technique: an enumerator of ShadowTechnique and its name (scene/render_settings),
// its file here, a member and a case in build() and addMemory().
// Cost: only the frame's technique is built (the shadow-error view also builds the ray-traced
// reference); see each technique's file.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/parallel.h"
#include "raster/framebuffer.h"
#include "raster/rasterizer.h"
#include "raster/vertex_stage.h"
#include "scene/render_settings.h"
#include "scene/scene.h"
#include "shadows/irregular_zbuffer.h"
#include "shadows/planar_shadows.h"
#include "shadows/raytraced.h"
#include "shadows/screen_shadows.h"
#include "shadows/shadow_map.h"
#include "shadows/shadow_volumes.h"

namespace lucerna::shadows {

// The technique a frame builds: the selected one for the lit views (none for the other colour
// and geometric views); for the shadow views the selected one, shadow maps when none is
// selected; always shadow maps for shadow-map and the irregular z-buffer for izb-samples.
ShadowTechnique techniqueFor(const RenderSettings& settings);

// What building a frame's shadows reads.
struct ShadowInputs {
    const Scene& scene;
    const RenderSettings& settings;
    const ThreadPool& pool;
    raster::Rasterizer& rasterizer;
    Mat4f clipFromWorld;  // the camera's
    // The frame's vertex stage: the screen-space techniques' camera pass draws its opaque draws
    // with its world positions (lent for the pass and handed back unchanged).
    raster::VertexStage& vertices;
};

class Shadows {
public:
    // Builds techniqueFor(settings) (and, for the shadow-error view, the ray-traced reference).
    // Returns the milliseconds spent on the frame's technique, or nothing when it has none.
    std::optional<double> build(const ShadowInputs& in);

    // The frame's technique as the lighting asks it; null: no shadows this frame.
    const ShadowProvider* provider() const { return provider_; }
    // The shadow-error view's reference: the ray-traced shadows, built by build() for that view.
    const ShadowProvider* reference() const { return &rays_; }

    // The light a shadow view shows: `debugLight` (ShadowOptions::debugLight) when it casts
    // shadows this frame, else with debugLight < 0 the first light that does; −1 for none.
    int viewLight(const Scene& scene, int debugLight) const;
    // Shadow-map view: the first view of light `source`'s map, or null (no map this frame).
    const LightView* shadowMapView(int source) const;
    // izb-samples view: the grid's sample counts of light `source`, or null (the frame's
    // technique is not the irregular z-buffer, or the light has no grid).
    const IrregularZBuffer::CellCounts* izbCellCounts(int source) const;

    // The memory the frame's technique holds, by name, appended to `memory` (FrameStats).
    void addMemory(std::vector<std::pair<std::string, size_t>>& memory) const;
    // Screen-space techniques: lanes answered by the fallback rays this frame (0 otherwise).
    size_t fallbackLanes() const;

private:
    ShadowMaps maps_;
    RayTracedShadows rays_;
    CameraSamples cameraSamples_;
    raster::Framebuffer sampleTarget_;  // the camera pass's depth; stencil for shadow volumes
    IrregularZBuffer izb_{ShadowOptions{}};
    ShadowVolumes volumes_;
    PlanarShadows planar_;
    ScreenShadows screen_;
    ShadowTechnique technique_ = ShadowTechnique::None;
    const ShadowProvider* provider_ = nullptr;

    void buildScreen(const ShadowInputs& in, ScreenTechnique& technique);
};

}  // namespace lucerna::shadows
