// The floating-point control register of the calling thread (see fast_math.h).
//
// This is the one place outside src/simd that touches MXCSR: src/simd holds only the lane types
// and is header-only, and FTZ/DAZ is a per-thread setting that the lighting kernel's callers
// (pipelines, benchmarks) need, so it lives beside the kernel whose speed depends on it.
#include "shading/fast_math.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

namespace lucerna::shading {

unsigned enableFlushToZero() {
    const unsigned previous = _mm_getcsr();
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    return previous;
}

void restoreFloatControl(unsigned previousMxcsr) {
    _mm_setcsr(previousMxcsr);
}

}  // namespace lucerna::shading
