// The frame loop every bench mode times with.
#pragma once

#include <functional>
#include <limits>
#include <vector>

#include "core/frame_stats.h"
#include "render/renderer.h"
#include "scene/render_settings.h"
#include "scene/scene.h"

// The frames a bench mode times: one warm-up frame (first-touch allocation, texture mip chains,
// caches), then `frames` timed ones; stops after the first timed frame when that one took longer
// than `budgetMs` (one frame says enough). `onFrame`, when set, is called after every frame,
// the warm-up included (a progress line).
struct TimedFrames {
    std::vector<double> frameMs;
    lucerna::PassTimes passes;
    lucerna::FrameStats last;
};
TimedFrames timeFrames(lucerna::Renderer& renderer, const lucerna::Scene& scene,
                       const lucerna::RenderSettings& settings, int frames,
                       double budgetMs = std::numeric_limits<double>::infinity(),
                       const std::function<void()>& onFrame = {});
