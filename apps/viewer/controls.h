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

// A panel's rectangle in window pixels, as ImGui placed it this frame.
struct PanelRect {
    float x = 0, y = 0, width = 0, height = 0;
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
    // The panels' font (uiFontPixels of the window height) and where they were drawn (the
    // run's `--stats json` reports them).
    float fontPx = 13;
    std::string fontName;
    PanelRect controlsRect, statsRect;
};

// The panels' font size for a window `height` pixels high: height / 36, within [13, 32] (15 px
// at 540, 30 px at 1080).
float uiFontPixels(int height);

// The controls panel's width for a window `width` pixels wide with `fontPx` text: 17 em,
// within [20 %, 26 %] of the window (250 px at 960 × 540, 499 px at 1920 × 1080).
float controlsWidth(int width, float fontPx);

struct OverlayInfo {
    const FrameStats* stats = nullptr;  // the last rendered frame's
    const FrameHistory* history = nullptr;
    int windowWidth = 0, windowHeight = 0;
    PanelRect* rect = nullptr;  // set to where the overlay was drawn
};

// The controls: at the window's right edge, controlsWidth() wide, as tall as its open sections
// (collapsible; "render" open at the start) up to the window's height, with a scroll bar beyond.
void drawControls(ViewerState& state, UiState& ui);
void drawStats(const ViewerState& state, const OverlayInfo& info);

}  // namespace lucerna::viewer
