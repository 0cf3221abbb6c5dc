// Ray-traced shadows as a frame's shadow provider (`--shadows raytraced` in the
// pipelines): the Embree BVH of the scene (src/raytrace/embree_scene.h) built before the
// pipeline runs, and one shadow ray per fragment per prepared light — an area light's fixed
// sample points each get their ray, so the penumbra is the exact visibility of the samples the
// shading kernel lights with (raytrace::sampleShadows' answer). The rays, their robust offsets
// and their cost are those of src/raytrace/shadow_rays.h (16-ray packets, rtcOccluded16);
// this file only adapts them to ShadowProvider. Parameters: none beyond the lights'
// (ShadowOptions::areaSamples sets an area light's sample count, for lighting and rays alike).
// Artifacts: none (the ground truth); cost: one packet per pack and prepared light, about
// 25 M rays per CPU-second on the atrium (docs/techniques/raytraced-shadows.md).
#pragma once

#include <memory>

#include "core/parallel.h"
#include "raytrace/embree_scene.h"
#include "scene/render_settings.h"
#include "scene/scene.h"
#include "shadows/shadow_provider.h"

namespace lucerna::shadows {

class RayTracedShadows final : public ShadowProvider {
public:
    // Builds the BVH (every object) and marks the lights that cast shadows (at most
    // options.maxLights). Returns the milliseconds spent. transparentOccludes = false: shadow
    // rays pass through objects with opacity < 1 (raytrace::EmbreeSceneOptions).
    // bvh: a BVH already built over this scene's geometry with the same transparentOccludes
    // (the ray-traced methods keep theirs while the geometry does not change): used as it is.
    double build(const Scene& scene, const ShadowOptions& options, const ThreadPool& pool,
                 bool transparentOccludes = true,
                 std::shared_ptr<const raytrace::EmbreeScene> bvh = nullptr);

    FloatL visibility(const Vec3L& p, const Vec3L& ng, const shading::PreparedLight& light,
                      const MaskL& active, const IntL& pixel) const override;
    bool perSource() const override { return false; }

    const raytrace::EmbreeScene* scene() const { return embree_.get(); }
    const std::shared_ptr<const raytrace::EmbreeScene>& shared() const { return embree_; }

    size_t memoryBytes() const;

private:
    std::shared_ptr<const raytrace::EmbreeScene> embree_;
};

}  // namespace lucerna::shadows
