// Fixed-function state of one raster pass: depth test and write, stencil test and operations,
// colour write and blending. The defaults are an ordinary opaque pass.
#pragma once

#include <cstdint>

namespace lucerna::raster {

enum class CompareFunc { Never, Less, LessEqual, Equal, Greater, GreaterEqual, NotEqual, Always };

enum class StencilOp { Keep, Zero, Replace, IncrementWrap, DecrementWrap, IncrementClamp,
                       DecrementClamp, Invert };

struct StencilFaceOps {
    StencilOp stencilFail = StencilOp::Keep;  // stencil test failed
    StencilOp depthFail = StencilOp::Keep;    // stencil passed, depth failed (z-fail volumes)
    StencilOp pass = StencilOp::Keep;         // both passed
};

struct StencilState {
    bool enabled = false;
    CompareFunc func = CompareFunc::Always;  // (ref & readMask) func (stencil & readMask)
    uint8_t ref = 0;
    uint8_t readMask = 0xff;
    uint8_t writeMask = 0xff;
    StencilFaceOps front, back;  // chosen by the triangle's facing
};

enum class BlendMode {
    None,      // dst = src
    Alpha,     // dst = src·αs + dst·(1 − αs)  (non-premultiplied "over")
    Additive,  // dst = dst + src
};

struct PassState {
    CompareFunc depthFunc = CompareFunc::Less;
    bool depthWrite = true;
    StencilState stencil;
    bool colorWrite = true;
    BlendMode blend = BlendMode::None;
};

}  // namespace lucerna::raster
