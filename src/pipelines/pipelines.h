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

// How a pipeline's opaque shading pass draws: in scene order or nearest first, and after a
// depth pre-pass (which leaves it only the visible fragments, one per pixel) or not. The
// overdraw view draws the same way, so that it counts the fragments the pipeline shades.
struct OpaqueShading {
    bool frontToBack = false;
    bool prepass = false;
};

struct Pipelines {
    ForwardPipeline forward;
    DeferredPipeline deferred;
    ForwardPlusPipeline forwardPlus;
    ClusteredPipeline clustered;

    void render(PipelineKind kind, PipelineContext& frame);
    OpaqueShading opaqueShading(const RenderSettings& settings) const;
};

}  // namespace lucerna::pipelines
