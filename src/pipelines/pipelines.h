// The pipelines, one of each, selected per frame by RenderSettings::pipeline. A
// closed set dispatched once per frame: each keeps its buffers (light lists, G-buffer) from
// frame to frame. forward.cpp, deferred.cpp, forward_plus.cpp and clustered.cpp each open with
// the doc block of their technique.
#pragma once

#include "pipelines/clustered.h"
#include "pipelines/deferred.h"
#include "pipelines/forward.h"
#include "pipelines/forward_plus.h"
#include "pipelines/pipeline_context.h"

namespace lucerna::pipelines {

struct Pipelines {
    ForwardPipeline forward;
    DeferredPipeline deferred;
    ForwardPlusPipeline forwardPlus;
    ClusteredPipeline clustered;

    void render(PipelineKind kind, PipelineContext& frame);
};

}  // namespace lucerna::pipelines
