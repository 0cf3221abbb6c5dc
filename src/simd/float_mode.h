// The floating-point mode of the calling thread for the lighting kernels: flush-to-zero (FTZ,
// results below 2^−126 become 0) and denormals-are-zero (DAZ, such inputs read as 0).
//
// Why: a denormal operand or result costs a microcode assist on x86 (about 100 cycles on the
// machines of DESIGN §8); the kernel's tiny specular products (fastPow of a small base) and
// range windows make them common, and without FTZ/DAZ the lighting kernel runs 1.4–2.9× slower.
// Results: a denormal contribution is below 2^−126, so added to a colour it changes nothing
// at float precision; only a sum that is itself a denormal reads 0 instead.
//
// The mode is per thread (MXCSR on x86-64: a read and two writes to take the guard, a write to
// drop it): a pass on the thread pool takes the guard inside its parallel-for body, once per
// chunk of tiles, so every worker that runs the kernel has it (the Rasterizer's passes of a
// program with kFlushDenormals, DeferredPipeline's lighting). Builds without SSE have no such
// mode: the guard does nothing.
#pragma once

#if defined(__SSE__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#endif

namespace lucerna::simd {

// While it lives, FTZ and DAZ are on in the calling thread; its destructor restores the mode it
// found. `enable` false: does nothing (for passes that take it conditionally).
class FlushDenormals {
public:
    explicit FlushDenormals(bool enable = true) : enabled_(enable) {
#if defined(__SSE__)
        if (!enabled_) return;
        saved_ = _mm_getcsr();
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#endif
    }
    ~FlushDenormals() {
#if defined(__SSE__)
        if (enabled_) _mm_setcsr(saved_);
#endif
    }
    FlushDenormals(const FlushDenormals&) = delete;
    FlushDenormals& operator=(const FlushDenormals&) = delete;

    // Whether FTZ and DAZ are both on in the calling thread now.
    static bool active() {
#if defined(__SSE__)
        return _MM_GET_FLUSH_ZERO_MODE() == _MM_FLUSH_ZERO_ON &&
               _MM_GET_DENORMALS_ZERO_MODE() == _MM_DENORMALS_ZERO_ON;
#else
        return false;
#endif
    }

private:
    bool enabled_;
    unsigned saved_ = 0;
};

}  // namespace lucerna::simd
