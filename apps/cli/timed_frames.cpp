#include "timed_frames.h"

using namespace lucerna;

TimedFrames timeFrames(Renderer& renderer, const Scene& scene, const RenderSettings& settings,
                       int frames, double budgetMs, const std::function<void()>& onFrame) {
    TimedFrames t;
    Frame frame;
    for (int f = 0; f < frames + 1; ++f) {
        renderer.render(scene, settings, frame);
        if (onFrame) onFrame();
        if (f == 0) continue;
        t.last = frame.stats;
        t.frameMs.push_back(t.last.frameMs);
        t.passes.add(t.last);
        if (f == 1 && t.last.frameMs > budgetMs) break;
    }
    return t;
}
