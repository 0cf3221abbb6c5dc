// `lucerna view [SCENE]`: a window over the Renderer (SDL2 streaming texture, Dear ImGui
// controls and stats). Interactive by default; with `frames` > 0 it runs that many frames with
// a scripted camera and exits (the headless mode the tests run under Xvfb or SDL's dummy
// video driver).
#pragma once

#include <functional>
#include <string>

#include "controls.h"
#include "io/scene_loader.h"
#include "viewer_state.h"

namespace lucerna::viewer {

struct ViewerOptions {
    std::string source = "builtin:demo";  // what `scene` was loaded from
    LoadedScene scene;
    RenderSettings settings;  // the starting settings (scene defaults and options applied)
    GeneratedLights generated;
    LightAnimation animation;
    int windowWidth = 0, windowHeight = 0;  // 0: the render size
    // Render size follows the window: width = window width × scale (height likewise).
    bool followWindow = false;
    float renderScale = 1.0f;
    bool orbit = true;                              // start in orbit mode (false: fly)
    UiState::Panels panels = UiState::Panels::All;  // Tab cycles all → stats → none
    bool vsync = false;
    // Headless: > 0 runs this many frames (camera swinging ±20° about its target, animation
    // at 60 steps per second) and exits.
    int frames = 0;
    // Written after the last frame (and by F12 with numbered names): PATH the window as shown
    // (scene and overlay), PATH minus ".png" plus ".frame.png" the rendered frame alone, and
    // plus ".json" the saved view (`lucerna render --settings` reproduces the frame exactly).
    std::string screenshot;
    std::string screenshotDir = ".";  // where F12 writes lucerna-NNNN.png
    bool statsJson = false;           // print the run's statistics as JSON on exit
    // Interactive (frames == 0, no script) only where someone can see the window: SDL's
    // offscreen and dummy drivers and xvfb-run's X server are refused (checkVisibleDisplay),
    // unless this is set.
    bool anyDisplay = false;
    // Called at the start of every loop iteration with its index and the number of frames
    // shown so far, before the events are read: a script can push SDL events (keys, mouse,
    // SDL_QUIT) to drive the window (the tests do).
    std::function<void(int iteration, int framesShown)> script;
};

// Runs the window until closed (or `frames` frames). Throws Error when no window can be
// opened (no display: run under xvfb-run or with SDL_VIDEODRIVER=dummy), when an interactive
// run would open one no one can see (see anyDisplay), or a file can't be written. Returns the
// process exit code.
int runViewer(ViewerOptions options);

}  // namespace lucerna::viewer
