#include "shadows/raytraced.h"

#include "core/timer.h"
#include "raytrace/shadow_rays.h"

namespace lucerna::shadows {

double RayTracedShadows::build(const Scene& scene, const ShadowOptions& options,
                               const ThreadPool& pool, bool transparentOccludes,
                               std::shared_ptr<const raytrace::EmbreeScene> bvh) {
    Timer timer;
    if (bvh) {
        embree_ = std::move(bvh);
    } else {
        raytrace::EmbreeSceneOptions embreeOptions;
        embreeOptions.transparentOccludes = transparentOccludes;
        embree_ = std::make_shared<const raytrace::EmbreeScene>(scene, pool, embreeOptions);
    }
    casts_.assign(scene.lights.size(), 0);
    int count = 0;
    for (size_t i = 0; i < scene.lights.size(); ++i)
        if (scene.lights[i].castsShadows && count < options.maxLights) casts_[i] = 1, ++count;
    return timer.elapsedMs();
}

FloatL RayTracedShadows::visibility(const Vec3L& p, const Vec3L& ng,
                                    const shading::PreparedLight& light, const MaskL& active,
                                    const IntL& /*pixel*/) const {
    if (!embree_) return FloatL(1.0f);
    return raytrace::visibility(*embree_, p, ng, light, active);
}

size_t RayTracedShadows::memoryBytes() const {
    return embree_ ? size_t(embree_->memoryBytes()) : 0;
}

}  // namespace lucerna::shadows
