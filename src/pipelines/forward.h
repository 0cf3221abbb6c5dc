// Forward rendering: each object shaded as it is drawn, with the lights that reach its bounds
// (forward.cpp has the technique's doc block).
#pragma once

#include <vector>

#include "pipelines/pipeline_context.h"

namespace lucerna::pipelines {

// Whether `light` can reach any point of `bounds` (directional and infinite-range lights
// always; otherwise its range sphere touches the box). Conservative and exact at the range:
// a light that fails contributes exactly 0 everywhere in the box.
bool reachesBounds(const shading::PreparedLight& light, const Bounds3f& bounds);

// The light list of a fragment's object.
struct ObjectLightLists {
    const std::vector<std::vector<shading::PreparedLight>>* lists;
    template <class Fn>
    void forEach(const raster::Fragments& f, Fn&& fn) const {
        fn(std::span<const shading::PreparedLight>((*lists)[f.triangle->drawId]), f.active);
    }
};

class ForwardPipeline {
public:
    void render(PipelineContext& frame);

private:
    std::vector<std::vector<shading::PreparedLight>> lists_;  // per object
    std::vector<raster::DrawCall> sorted_;
};

}  // namespace lucerna::pipelines
