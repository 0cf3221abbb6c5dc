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

}  // namespace lucerna::pipelines
