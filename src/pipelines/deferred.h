// Deferred shading: a geometry pass fills the G-buffer, a lighting pass shades each light over
// the pixels of its screen-space volume, a transparent pass draws the blended objects forward
// on top (deferred.cpp has the technique's doc block, gbuffer.h the G-buffer's layout).
#pragma once

#include <cstdint>
#include <vector>

#include "pipelines/gbuffer.h"
#include "pipelines/pipeline_context.h"

namespace lucerna::pipelines {

// The view a light volume is projected into.
struct VolumeView {
    Mat4f viewFromWorld;  // rigid (lookAt)
    Mat4f clipFromView;   // OpenGL perspective or orthographic
    bool orthographic = false;
    float zNear = 0.1f;
    int width = 0, height = 0;
};

// Where a light can contribute: a pixel rectangle (inclusive, clipped to the viewport) and an
// interval of view depth D = −z_view. Every pixel whose visible point the light reaches (d <
// range inside its cone) lies in the rectangle and has its D in [zMin, zMax]; outside them the
// light contributes exactly 0 (illumination.h's range window). Directional lights and lights
// of infinite range cover the screen and all depths.
struct LightVolume {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
    float zMin = 0.0f, zMax = 0.0f;
    bool empty() const { return x0 > x1 || y0 > y1; }
};

// The volume of one light: the sphere of its range (for a spot with a cone narrower than 90°,
// the smaller sphere around the cone's spherical sector), projected by its tangent planes
// (perspective) or directly (orthographic); a sphere that reaches the near plane or contains the
// eye gets the whole viewport. The depth bounds are the sphere's [D_c − R, D_c + R].
LightVolume lightVolume(const shading::PreparedLight& light, const VolumeView& view);

class DeferredPipeline {
public:
    void render(PipelineContext& frame);

    const GBuffer& gbuffer() const { return gbuffer_; }

private:
    void cullLights(PipelineContext& frame);
    void lightingPass(PipelineContext& frame);
    void gbufferView(PipelineContext& frame);
    void transparentPass(PipelineContext& frame);

    GBuffer gbuffer_;
    std::vector<LightVolume> volumes_;               // per prepared light
    std::vector<std::vector<uint32_t>> tileLights_;  // per tile: lights whose rect touches it
    std::vector<std::vector<shading::PreparedLight>> transparentLists_;  // per object
};

}  // namespace lucerna::pipelines
