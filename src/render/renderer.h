// The library's front door: a Scene and RenderSettings in, an Image and FrameStats out.
// A Renderer owns the thread pool and the buffers it reuses from frame to frame; it holds no
// scene state, so any scene can be rendered with any settings in any order.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/frame_stats.h"
#include "core/image.h"
#include "scene/render_settings.h"
#include "scene/scene.h"

namespace lucerna {

struct Frame {
    Image image;
    // How the image should be written: the settings' encoding for the colour views (shaded, the
    // terms, albedo: DebugViewInfo::encoding); Linear for the other debug views, whose values
    // are already display values (a normal is n·0.5 + 0.5 as is).
    Encoding encoding = Encoding::Srgb;
    FrameStats stats;
    // Set by the caller: also encode the image to 8-bit RGBA, width × height × 4 bytes from the
    // top row (encode8 with `encoding`: the bytes its PNG holds), fused with the resolve (the
    // viewer's texture).
    bool wantRgba8 = false;
    std::vector<uint8_t> rgba8;
    // The ray-traced methods (RenderSettings::method other than Raster): the mean radiance of
    // the samples per pixel, linear and unclamped, before exposure and tone curve (what an EXR
    // of the reference should hold); empty for the raster method.
    Image radiance;
    // Set by the caller: the scene and settings are those of this frame's last render — the
    // ray-traced methods add their samples to the image instead of starting over (progressive
    // rendering). Ignored by the raster method.
    bool accumulate = false;
    // Set by the caller: > 0, the ray-traced methods trace this many samples per pixel this
    // frame (a progressive pass) instead of the settings' count, which stays the image's target
    // (Whitted's single centred sample, for one).
    int passSamples = 0;
};

class Renderer {
public:
    // threads <= 0: all hardware threads. Not copyable or movable: it owns the worker threads
    // and the buffers kept from frame to frame.
    explicit Renderer(int threads = 0);
    ~Renderer();

    int threadCount() const;

    // Validates settings (and the scene's camera choice) and checks the memory the frame needs
    // against the budget (render/memory_estimate.h), then renders. Throws Error for bad
    // settings, above the budget, and for an allocation that fails anyway (naming the frame);
    // never returns an image with NaN or infinity.
    Frame render(const Scene& scene, const RenderSettings& settings);
    // The same into an existing frame, reusing its image's storage (for interactive loops).
    void render(const Scene& scene, const RenderSettings& settings, Frame& frame);

private:
    void renderFrame(const Scene& scene, const RenderSettings& settings, Frame& frame);
    void renderTraced(const Scene& scene, const RenderSettings& settings, Frame& frame);

    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace lucerna
