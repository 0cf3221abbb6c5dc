// The viewer's Dear ImGui panels: the controls (every option the CLI has, the generated lights,
// per-light editing, the animation, the camera) and the stats overlay (frame rate, frame time,
// a stacked bar chart of the passes over the last seconds, triangles, lights per tile,
// resolution, threads, SIMD target).
#pragma once

#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "render/renderer.h"
#include "viewer_state.h"

namespace lucerna::viewer {

// One shown frame: when, how long the loop and the render took, and the render's passes.
struct FrameSample {
    double time = 0;    // seconds since the viewer started
    double loopMs = 0;  // from the previous frame's start to this one's (1000 / fps)
    double renderMs = 0;
    std::vector<std::pair<std::string, double>> passes;
};

// The last few seconds of frames, and the smoothed figures the overlay prints.
class FrameHistory {
public:
    static constexpr double kSeconds = 3.0;
    void add(FrameSample sample);
    const std::deque<FrameSample>& samples() const { return samples_; }
    double smoothedLoopMs() const { return loopMs_; }
    double smoothedRenderMs() const { return renderMs_; }

private:
    std::deque<FrameSample> samples_;
    double loopMs_ = 0, renderMs_ = 0;  // exponential moving averages (α = 0.1)
};

struct UiState {
    // What is drawn over the frame: the controls and the stats, the stats alone, or nothing
    // (Tab cycles through them).
    enum class Panels { All, Stats, None } panels = Panels::All;
    int selectedLight = 0;
    int sceneCamera = 0;
    bool followWindow = false;  // render size = window size × renderScale
    float renderScale = 1.0f;
    std::string error;      // the settings' validation message (the last good frame stays)
    std::string lastSaved;  // the last screenshot written, or why it failed
    // Set by the panels, consumed by the loop.
    bool requestScreenshot = false, requestFrameScene = false, requestCamera = false;
};

struct OverlayInfo {
    const FrameStats* stats = nullptr;  // the last rendered frame's
    const FrameHistory* history = nullptr;
    int windowWidth = 0, windowHeight = 0;
};

void drawControls(ViewerState& state, UiState& ui);
void drawStats(const ViewerState& state, const OverlayInfo& info);

}  // namespace lucerna::viewer
