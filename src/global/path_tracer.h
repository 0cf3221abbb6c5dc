// Path tracing (`--method path`): the physically based reference. See path_tracer.cpp's opening
// comment for the estimator, its sources, its parameters and its cost.
#pragma once

#include <cstdint>

#include "core/parallel.h"
#include "global/accumulation.h"
#include "global/trace_scene.h"

namespace lucerna::global {

// Adds samples [first, first + count) of every pixel to `acc` (sized to the settings' width and
// height): the radiance of one path per sample, unclamped.
void tracePaths(const TraceScene& scene, uint32_t first, uint32_t count, Accumulation& acc,
                const ThreadPool& pool, TraceCounters& counters);

}  // namespace lucerna::global
