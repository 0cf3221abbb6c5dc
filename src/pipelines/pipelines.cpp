#include "pipelines/pipelines.h"

#include "core/error.h"

namespace lucerna::pipelines {

void Pipelines::render(PipelineKind kind, PipelineContext& frame) {
    switch (kind) {
        case PipelineKind::Forward:
            forward.render(frame);
            return;
        case PipelineKind::Deferred:
            deferred.render(frame);
            return;
        case PipelineKind::ForwardPlus:
            forwardPlus.render(frame);
            return;
        case PipelineKind::Clustered:
            clustered.render(frame);
            return;
        default:
            break;
    }
    fail("pipeline {} is not available in this build", toString(kind));
}

}  // namespace lucerna::pipelines
