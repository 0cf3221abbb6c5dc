#include "global/path_tracer.h"

#include "core/error.h"

namespace lucerna::global {

void tracePaths(const TraceScene&, uint32_t, uint32_t, Accumulation&, const ThreadPool&,
                TraceCounters&) {
    fail("--method path: not built in yet");
}

}  // namespace lucerna::global
