// Fixed-function state of one raster pass: depth test and write, stencil test and operations,
// colour write and blending. The defaults are an ordinary opaque pass.
#pragma once

#include <cstdint>

namespace lucerna::raster {

enum class CompareFunc { Never, Less, LessEqual, Equal, Greater, GreaterEqual, NotEqual, Always };

enum class StencilOp {
    Keep,
    Zero,
    Replace,
    IncrementWrap,
    DecrementWrap,
    IncrementClamp,
    DecrementClamp,
    Invert
};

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
    // Packed shading (rasterizer.h, rasterizeTilePacked): each tile's triangles are all
    // rasterized first, keeping at each pixel the last fragment to pass depth and stencil;
    // then those fragments alone are shaded, block by block, the lanes of several triangles
    // of one draw in one call of the program where it accepts them (FragmentProgram::packs).
    // The result is that of shading as drawn whenever the last passing fragment alone decides
    // a pixel: no blending (the flag is ignored with blending). One exception, at exact depth
    // ties under depth test Equal: the first fragment drawn is shaded, not the last, so that a
    // pre-pass with Less followed by an Equal pass shows what one pass with Less shows (the
    // triangle drawn first), as forward and deferred shading do. Meant for passes that shade
    // each pixel once anyway — after a depth pre-pass, with depth test Equal — whose small
    // triangles would otherwise leave most of each 16-lane pack empty (GPUs pack the quads of
    // several triangles into one warp for the same reason).
    bool packFragments = false;

    // A pass that writes the stencil only (no colour, no depth): the depth test `depthFunc`,
    // the stencil test `stencilFunc` against `ref`, and the per-face operations left to set.
    static PassState stencilOnly(CompareFunc depthFunc, CompareFunc stencilFunc, uint8_t ref) {
        PassState st;
        st.depthFunc = depthFunc;
        st.depthWrite = false;
        st.colorWrite = false;
        st.stencil.enabled = true;
        st.stencil.func = stencilFunc;
        st.stencil.ref = ref;
        return st;
    }
};

}  // namespace lucerna::raster
