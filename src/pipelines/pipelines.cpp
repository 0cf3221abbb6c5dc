#include "pipelines/pipelines.h"

#include "core/error.h"

namespace lucerna::pipelines {

void Pipelines::render(PipelineKind kind, PipelineContext& frame) {
    // clang-format off
    switch (kind) {
        case PipelineKind::Forward:     return forward.render(frame);
        case PipelineKind::Deferred:    return deferred.render(frame);
        case PipelineKind::ForwardPlus: return forwardPlus.render(frame);
        case PipelineKind::Clustered:   return clustered.render(frame);
        default: break;
    }
    // clang-format on
    fail("pipeline {} is not available in this build", toString(kind));
}

OpaqueShading Pipelines::opaqueShading(const RenderSettings& settings) const {
    switch (settings.pipeline) {
        case PipelineKind::Forward:
            return {settings.forward.sortFrontToBack, settings.forward.depthPrepass};
        case PipelineKind::ForwardPlus:
            return {false, true};
        case PipelineKind::Clustered:
            return {false, clustered.options.depthPrepass};
        default:
            return {};  // deferred: the G-buffer pass, in scene order
    }
}

}  // namespace lucerna::pipelines
