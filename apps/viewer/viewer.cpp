// The viewer's window and loop (SDL2): events to the camera and the panels, the Renderer's
// frame encoded into a streaming texture (the same bytes its PNG would hold), the texture
// scaled to the window, Dear ImGui on top, screenshots read back from the renderer.
#include "viewer.h"

#include <SDL.h>
#include <imgui.h>
#include <imgui_impl_sdl.h>
#include <imgui_impl_sdlrenderer.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>

#include "controls.h"
#include "core/error.h"
#include "core/statistics.h"
#include "core/timer.h"
#include "frame_worker.h"
#include "io/image_io.h"
#include "io/stats_json.h"
#include "render/frame_warnings.h"
#include "simd/simd.h"

namespace lucerna::viewer {

namespace {

struct SdlDeleter {
    void operator()(SDL_Window* w) const { SDL_DestroyWindow(w); }
    void operator()(SDL_Renderer* r) const { SDL_DestroyRenderer(r); }
    void operator()(SDL_Texture* t) const { SDL_DestroyTexture(t); }
};
template <class T>
using SdlPtr = std::unique_ptr<T, SdlDeleter>;

// SDL and Dear ImGui set up and torn down in order.
struct Session {
    Session() {
        if (SDL_Init(SDL_INIT_VIDEO) != 0)
            fail(
                "cannot start SDL's video: {} (no display? run under xvfb-run, or set "
                "SDL_VIDEODRIVER=dummy)",
                SDL_GetError());
    }
    ~Session() {
        if (imgui) {
            ImGui_ImplSDLRenderer_Shutdown();
            ImGui_ImplSDL2_Shutdown();
            ImGui::DestroyContext();
        }
        renderer.reset();
        window.reset();
        SDL_Quit();
    }
    SdlPtr<SDL_Window> window;
    SdlPtr<SDL_Renderer> renderer;
    bool imgui = false;
};

// An interactive run needs a window someone can see: without a display SDL falls back to its
// offscreen (or, asked, its dummy) driver, and xvfb-run's X server (recognised by the
// XAUTHORITY file xvfb-run makes, /tmp/xvfb-run.XXXXXX/Xauthority) shows nothing; either would
// run forever. Throws Error saying how to get a window or a headless screenshot.
void checkVisibleDisplay() {
    const char* current = SDL_GetCurrentVideoDriver();
    const std::string driver = current ? current : "";
    const char* auth = std::getenv("XAUTHORITY");
    const bool xvfb =
        driver == "x11" && auth && std::string_view(auth).find("/xvfb-run.") != std::string::npos;
    if (driver != "offscreen" && driver != "dummy" && !xvfb) return;
    fail(
        "no window anyone can see ({}): the interactive viewer would run forever. On a desktop "
        "run it there (or over ssh -X); headless, render frames and a screenshot: lucerna view "
        "SCENE --frames N --screenshot out.png (under xvfb-run or SDL_VIDEODRIVER=dummy), or "
        "lucerna render SCENE -o out.png; --any-display runs the interactive viewer anyway",
        xvfb ? "xvfb-run's virtual X server" : "SDL's " + driver + " video driver");
}

std::string withoutPng(const std::string& path) {
    const std::string ext = ".png";
    if (path.size() > ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0)
        return path.substr(0, path.size() - ext.size());
    return path;
}

// The renderer's output as shown (the scene and the panels), read back as 8-bit RGBA.
void writeWindow(SDL_Renderer* r, const std::string& path) {
    int w = 0, h = 0;
    if (SDL_GetRendererOutputSize(r, &w, &h) != 0 || w <= 0 || h <= 0)
        fail("{}: cannot read the window's size: {}", path, SDL_GetError());
    std::vector<uint8_t> bytes(size_t(w) * size_t(h) * 4);
    if (SDL_RenderReadPixels(r, nullptr, SDL_PIXELFORMAT_RGBA32, bytes.data(), w * 4) != 0)
        fail("{}: cannot read the window back: {}", path, SDL_GetError());
    for (size_t i = 3; i < bytes.size(); i += 4) bytes[i] = 255;  // opaque, as shown
    writePngBytes(path, w, h, bytes, Encoding::Srgb);  // the bytes as the display shows them
}

// The run's figures for `--stats json`; the first frame (caches, page faults) is left out.
struct RunStats {
    std::vector<double> loopMs, renderMs, uploadMs, uiMs, presentMs;
    PassTimes passes;
    void add(double loop, double render, const FrameStats& s) {
        loopMs.push_back(loop);
        renderMs.push_back(render);
        passes.add(s);
    }
};

// The texture's rows: the frame's 8-bit bytes, which the renderer encoded in its resolve
// (encode8: the bytes writePng writes).
void upload(SDL_Texture* texture, const Frame& frame) {
    void* pixels = nullptr;
    int pitch = 0;
    if (SDL_LockTexture(texture, nullptr, &pixels, &pitch) != 0)
        fail("cannot lock the frame's texture: {}", SDL_GetError());
    const size_t row = size_t(frame.image.width()) * 4;
    for (int y = 0; y < frame.image.height(); ++y)
        std::memcpy(static_cast<uint8_t*>(pixels) + size_t(y) * size_t(pitch),
                    frame.rgba8.data() + size_t(y) * row, row);
    SDL_UnlockTexture(texture);
}

// The panels' font: DejaVu Sans (fonts-dejavu-core), or the file LUCERNA_VIEWER_FONT names;
// where it cannot be read, Dear ImGui's built-in font (ProggyClean, drawn for 13 px) scaled.
std::string uiFontPath() {
    const char* path = std::getenv("LUCERNA_VIEWER_FONT");
    return path ? path : "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
}

// Loads the panels' font at `px` pixels and scales the style's sizes to match (the dark style's
// sizes are made for 13 px); the renderer's font texture is rebuilt at the next frame. Returns
// the font's name.
std::string loadUiFont(float px) {
    ImGuiIO& io = ImGui::GetIO();
    io.Fonts->Clear();
    const std::string path = uiFontPath();
    std::string name = "Dear ImGui default (" + path + " not readable)";
    io.FontGlobalScale = 1.0f;
    if (std::ifstream(path, std::ios::binary).good() &&
        io.Fonts->AddFontFromFileTTF(path.c_str(), px)) {
        name = path;
    } else {
        io.Fonts->AddFontDefault();
        io.FontGlobalScale = px / 13.0f;
    }
    ImGuiStyle style;
    ImGui::StyleColorsDark(&style);
    style.ScaleAllSizes(px / 13.0f);
    ImGui::GetStyle() = style;
    ImGui_ImplSDLRenderer_DestroyFontsTexture();  // NewFrame builds it from the new atlas
    return name;
}

// The viewer's main loop, one step a method. Headless, in lockstep: iteration i submits frame
// i, shows frame i − 1 while it renders, then waits for it; the extra last iteration only shows
// (and screenshots) frame N − 1. Interactive: a frame is submitted whenever the worker is free
// and shown when it is done, while the panels and the camera run at up to ~60 Hz, so a slow
// frame (thousands of large lights) never freezes the controls.
class ViewerLoop {
public:
    explicit ViewerLoop(ViewerOptions options)
        : o_(std::move(options)),
          headless_(o_.frames > 0),
          state_(start(o_)),
          worker_(state_.scene()) {
        state_.generated = o_.generated;
        state_.animation = o_.animation;
        state_.camera.mode = o_.orbit ? CameraControl::Mode::Orbit : CameraControl::Mode::Fly;
        ui_.panels = o_.panels;
        ui_.followWindow = o_.followWindow;
        ui_.renderScale = std::clamp(o_.renderScale, 0.05f, 1.0f);
        ui_.sceneCamera =
            o_.settings.camera >= 0 ? o_.settings.camera : state_.scene().activeCamera;
        state_.prepareFrame().validate();  // bad options fail before a window opens
        scriptStart_ = state_.camera;
    }

    int run() {
        openWindow();
        const int iterations = headless_ ? o_.frames + 1 : std::numeric_limits<int>::max();
        for (int i = 0; running_ && i < iterations; ++i) step(i);
        if (o_.statsJson) printStats();
        return 0;
    }

private:
    // The CLI's fog options become the scene's fog, which the panel edits.
    static ViewerState start(ViewerOptions& o) {
        o.scene.scene.fog = o.settings.fog.appliedTo(o.scene.scene.fog);
        o.settings.fog = {};
        return ViewerState(std::move(o.scene), o.source, o.settings);
    }

    void openWindow() {
        sdl_.emplace();
        if (!headless_ && !o_.script && !o_.anyDisplay) checkVisibleDisplay();
        const int winW = o_.windowWidth > 0 ? o_.windowWidth : o_.settings.width;
        const int winH = o_.windowHeight > 0 ? o_.windowHeight : o_.settings.height;
        sdl_->window.reset(SDL_CreateWindow(fmt::format("Lucerna: {}", o_.source).c_str(),
                                            SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, winW,
                                            winH, SDL_WINDOW_RESIZABLE | SDL_WINDOW_ALLOW_HIGHDPI));
        if (!sdl_->window) fail("cannot open a {}x{} window: {}", winW, winH, SDL_GetError());
        SDL_SetHint(SDL_HINT_RENDER_SCALE_QUALITY, "linear");
        // SDL's software renderer unless SDL_RENDER_DRIVER says otherwise: on machines without a
        // GPU the OpenGL one runs on Mesa's llvmpipe, which took ~18 ms a frame to present the
        // texture and the panels under Xvfb against ~5 ms.
        SDL_SetHintWithPriority(SDL_HINT_RENDER_DRIVER, "software", SDL_HINT_DEFAULT);
        SDL_SetHint(SDL_HINT_RENDER_BATCHING, "1");  // off by default once a driver is named
        sdl_->renderer.reset(
            SDL_CreateRenderer(sdl_->window.get(), -1, o_.vsync ? SDL_RENDERER_PRESENTVSYNC : 0));
        if (!sdl_->renderer) fail("cannot create an SDL renderer: {}", SDL_GetError());
        sr_ = sdl_->renderer.get();

        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the working folder
        ImGui::StyleColorsDark();
        ImGui_ImplSDL2_InitForSDLRenderer(sdl_->window.get());
        ImGui_ImplSDLRenderer_Init(sr_);
        sdl_->imgui = true;
    }

    // The panels' font follows the window's height (uiFontPixels), reloaded when it changes.
    void scaleUi(int outH) {
        const float px = uiFontPixels(outH);
        if (px == ui_.fontPx && !ui_.fontName.empty()) return;
        ui_.fontName = loadUiFont(px);
        ui_.fontPx = px;
    }

    void step(int i) {
        const double now = clock_.elapsedMs() / 1000.0;
        const float dt = headless_ ? 1.0f / 60.0f : float(std::min(now - last_, 0.25));
        last_ = now;
        if (o_.script) o_.script(i, arrived_);
        const CameraInput input = pollEvents(dt);
        int outW = 0, outH = 0;
        SDL_GetRendererOutputSize(sr_, &outW, &outH);
        scaleUi(outH);
        moveCamera(i, dt, input, outW, outH);

        bool submitted = false;
        if (headless_ ? i < o_.frames : !worker_.busy()) submitted = submit();
        // Frame i − 1 is shown meanwhile.
        const Timer uploadTimer;
        uploadShown();
        const double uploadMs = uploadTimer.elapsedMs();
        const Timer uiTimer;
        drawWindow(outW, outH);
        const double uiMs = uiTimer.elapsedMs();
        screenshot(headless_ && i == o_.frames);
        const Timer presentTimer;
        SDL_RenderPresent(sr_);
        const double presentMs = presentTimer.elapsedMs();
        if (collect(now, submitted)) record(uploadMs, uiMs, presentMs);
    }

    // Events: the panels first, the camera gets what they do not want.
    CameraInput pollEvents(float dt) {
        ImGuiIO& io = ImGui::GetIO();
        CameraInput input;
        input.dt = dt;
        SDL_Event e;
        while (SDL_PollEvent(&e)) {
            ImGui_ImplSDL2_ProcessEvent(&e);
            if (e.type == SDL_QUIT) running_ = false;
            if (e.type == SDL_WINDOWEVENT && e.window.event == SDL_WINDOWEVENT_CLOSE)
                running_ = false;
            if (e.type == SDL_KEYDOWN && !e.key.repeat) {
                const SDL_Keycode k = e.key.keysym.sym;
                if (k == SDLK_F12) ui_.requestScreenshot = true;
                if (!io.WantCaptureKeyboard) {
                    if (k == SDLK_ESCAPE) running_ = false;
                    if (k == SDLK_TAB) ui_.panels = UiState::Panels((int(ui_.panels) + 1) % 3);
                    if (k == SDLK_f) ui_.requestFrameScene = true;
                }
            }
            if (e.type == SDL_MOUSEMOTION && !io.WantCaptureMouse) {
                const bool leftDrag = e.motion.state & SDL_BUTTON_LMASK;
                const bool rightDrag = e.motion.state & SDL_BUTTON_RMASK;
                if (rightDrag || (leftDrag && state_.camera.mode == CameraControl::Mode::Fly))
                    input.lookDx += float(e.motion.xrel), input.lookDy += float(e.motion.yrel);
                else if (leftDrag)
                    input.orbitDx += float(e.motion.xrel), input.orbitDy += float(e.motion.yrel);
            }
            if (e.type == SDL_MOUSEWHEEL && !io.WantCaptureMouse) input.wheel += e.wheel.preciseY;
        }
        if (!io.WantCaptureKeyboard) {
            const Uint8* keys = SDL_GetKeyboardState(nullptr);
            const SDL_Keymod mods = SDL_GetModState();
            input.forward = keys[SDL_SCANCODE_W], input.back = keys[SDL_SCANCODE_S];
            input.left = keys[SDL_SCANCODE_A], input.right = keys[SDL_SCANCODE_D];
            input.up = keys[SDL_SCANCODE_E] || keys[SDL_SCANCODE_SPACE];
            input.down = keys[SDL_SCANCODE_Q];
            input.slow = mods & KMOD_SHIFT, input.fast = mods & KMOD_CTRL;
        }
        return input;
    }

    // The panels' camera requests, then the fly/orbit camera (headless: it swings ±20° about
    // its target, back at the start on the last frame), the animation clock and the size.
    void moveCamera(int i, float dt, const CameraInput& input, int outW, int outH) {
        if (ui_.requestCamera) state_.useSceneCamera(ui_.sceneCamera), ui_.requestCamera = false;
        if (ui_.requestFrameScene) {
            state_.camera.frame(state_.bounds(),
                                float(state_.settings.width) / float(state_.settings.height));
            ui_.requestFrameScene = false;
        }
        if (headless_) {
            state_.camera = scriptStart_;
            state_.camera.mode = CameraControl::Mode::Orbit;
            state_.camera.turn(0.35f * std::sin(6.2831853f * float(i + 1) / float(o_.frames)),
                               0.0f);
        } else {
            state_.camera.update(input);
        }
        if (state_.animation.enabled) state_.time += dt;
        if (ui_.followWindow && outW > 0 && outH > 0) {
            state_.settings.width = std::max(16, int(float(outW) * ui_.renderScale));
            state_.settings.height = std::max(16, int(float(outH) * ui_.renderScale));
        }
    }

    // Starts a frame from the state as it is now (a bad combination of settings keeps the last
    // good frame on screen and says why).
    bool submit() {
        const RenderSettings& rs = state_.prepareFrame();
        try {
            rs.validate();
            worker_.submit(state_.savedView());
            ui_.error.clear();
            return true;
        } catch (const Error& err) {
            if (headless_) throw;
            ui_.error = err.what();
            return false;
        }
    }

    void uploadShown() {
        if (!shown_ || !fresh_) return;
        const Frame& frame = *shown_;
        if (!texture_ || texW_ != frame.image.width() || texH_ != frame.image.height()) {
            texW_ = frame.image.width(), texH_ = frame.image.height();
            texture_.reset(SDL_CreateTexture(sr_, SDL_PIXELFORMAT_RGBA32,
                                             SDL_TEXTUREACCESS_STREAMING, texW_, texH_));
            if (!texture_) fail("cannot create a {}x{} texture: {}", texW_, texH_, SDL_GetError());
        }
        upload(texture_.get(), frame);
        fresh_ = false;
    }

    // The panels and the frame, scaled to the window with its aspect kept (letterboxed).
    void drawWindow(int outW, int outH) {
        ImGui_ImplSDLRenderer_NewFrame();
        ImGui_ImplSDL2_NewFrame();
        ImGui::NewFrame();
        if (ui_.panels == UiState::Panels::All) drawControls(state_, ui_);
        if (ui_.panels != UiState::Panels::None)
            drawStats(state_, OverlayInfo{shown_ ? &shown_->stats : nullptr, &history_, outW, outH,
                                          &ui_.statsRect});
        ImGui::Render();
        SDL_SetRenderDrawColor(sr_, 0, 0, 0, 255);
        SDL_RenderClear(sr_);
        if (texture_ && outW > 0 && outH > 0) {
            const float scale = std::min(float(outW) / float(texW_), float(outH) / float(texH_));
            const int w = std::max(1, int(std::lround(float(texW_) * scale)));
            const int h = std::max(1, int(std::lround(float(texH_) * scale)));
            const SDL_Rect dst{(outW - w) / 2, (outH - h) / 2, w, h};
            SDL_RenderCopy(sr_, texture_.get(), nullptr, &dst);
        }
        ImGui_ImplSDLRenderer_RenderDrawData(ImGui::GetDrawData());
    }

    // F12, or --screenshot after the last frame: the window, the frame and its saved view.
    void screenshot(bool lastFrame) {
        if (!shown_ || !(ui_.requestScreenshot || (lastFrame && !o_.screenshot.empty()))) return;
        const std::string path =
            lastFrame && !o_.screenshot.empty()
                ? o_.screenshot
                : fmt::format("{}/lucerna-{:04d}.png", o_.screenshotDir, ++screenshots_);
        try {
            const std::string base = withoutPng(path);
            writeImage(base + ".frame.png", shown_->image, shown_->encoding);
            saveSavedView(base + ".json", worker_.frameView());
            writeWindow(sr_, path);
            ui_.lastSaved = "wrote " + path + " (+ .frame.png, .json)";
        } catch (const Error& err) {
            if (headless_) throw;
            ui_.lastSaved = err.what();
        }
        ui_.requestScreenshot = false;
    }

    // Frame i is done (headless); interactive: the panels wait out the rest of ~16 ms for the
    // frame in flight rather than take the render's cores, and the next frame starts as soon as
    // one is collected. True when a frame arrived.
    bool collect(double now, bool submitted) {
        const double budgetMs = 16.0 - (clock_.elapsedMs() - now * 1000.0);
        bool done = false;
        if (headless_ ? submitted : worker_.waitReady(std::max(budgetMs, 0.0))) {
            try {
                shown_ = &worker_.wait(shownRenderMs_);
                fresh_ = done = true;
            } catch (const Error& err) {
                if (headless_) throw;
                ui_.error = err.what();
            }
            if (!headless_) submit();
        }
        return done;
    }

    void record(double uploadMs, double uiMs, double presentMs) {
        const double t = clock_.elapsedMs() / 1000.0;
        const double intervalMs = arrived_ == 0 ? shownRenderMs_ : (t - lastArrival_) * 1000.0;
        lastArrival_ = t;
        if (arrived_ == 0)  // said once, of the first frame (the camera moves after it)
            for (const std::string& w : frameWarnings(shown_->stats))
                fmt::print(stderr, "warning: {}\n", w);
        history_.add(FrameSample{t, intervalMs, shownRenderMs_, shown_->stats.passes});
        // Statistics from the third frame: the first built the caches, the second's interval
        // holds the first's start-up.
        if (++arrived_ >= 3) {
            run_.add(intervalMs, shownRenderMs_, shown_->stats);
            run_.uploadMs.push_back(uploadMs), run_.uiMs.push_back(uiMs),
                run_.presentMs.push_back(presentMs);
        }
    }

    void printStats() const {
        nlohmann::ordered_json j;
        j["scene"] = o_.source;
        j["frames"] = arrived_;
        j["measured_frames"] = run_.loopMs.size();
        j["width"] = state_.settings.width;
        j["height"] = state_.settings.height;
        int outW = 0, outH = 0;
        SDL_GetRendererOutputSize(sr_, &outW, &outH);
        j["window_width"] = outW;
        j["window_height"] = outH;
        SDL_RendererInfo info{};
        SDL_GetRendererInfo(sr_, &info);
        j["sdl_video_driver"] = SDL_GetCurrentVideoDriver() ? SDL_GetCurrentVideoDriver() : "";
        j["sdl_renderer"] = info.name ? info.name : "";
        j["pipeline"] = toString(state_.settings.pipeline);
        j["shading"] = toString(state_.settings.shading);
        j["shadows"] = toString(state_.settings.shadows);
        j["view"] = toString(state_.settings.view);
        j["lights"] = state_.scene().lights.size();
        const double loopMedian = median(run_.loopMs);
        j["fps_median"] = loopMedian > 0 ? 1000.0 / loopMedian : 0.0;
        double total = 0;
        for (double ms : run_.loopMs) total += ms;
        j["fps_mean"] = total > 0 ? 1000.0 * double(run_.loopMs.size()) / total : 0.0;
        j["frame_ms"] = {{"median", loopMedian},
                         {"p90", percentile(run_.loopMs, 90)},
                         {"min", percentile(run_.loopMs, 0)},
                         {"max", percentile(run_.loopMs, 100)}};
        j["render_ms"] = {{"median", median(run_.renderMs)},
                          {"p90", percentile(run_.renderMs, 90)}};
        // Showing the previous frame while the next renders (medians): the texture upload
        // (encoding included), the panels (ImGui, drawing the texture and the panels), the
        // present.
        j["display_ms"] = {{"upload", median(run_.uploadMs)},
                           {"ui_and_draw", median(run_.uiMs)},
                           {"present", median(run_.presentMs)}};
        j["passes_median_ms"] = medianPassesJson(run_.passes);
        // The panels as last drawn: their font and rectangles (x, y, width, height in window
        // pixels; zero where hidden).
        const auto rect = [](const PanelRect& r) {
            return nlohmann::ordered_json::array({r.x, r.y, r.width, r.height});
        };
        j["ui"] = {
            {"font", ui_.fontName},
            {"font_px", ui_.fontPx},
            {"controls", rect(ui_.panels == UiState::Panels::All ? ui_.controlsRect : PanelRect{})},
            {"stats", rect(ui_.panels != UiState::Panels::None ? ui_.statsRect : PanelRect{})}};
        if (shown_) {
            const FrameStats& s = shown_->stats;
            j["triangles_in"] = s.trianglesIn;
            j["triangles_rasterized"] = s.trianglesRasterized;
            if (!s.lightListCell.empty()) j["light_lists"] = lightListsJson(s);
            j["threads"] = s.threads;
        }
        j["simd"] = simd::targetName();
        fmt::print("{}\n", j.dump());
    }

    ViewerOptions o_;
    const bool headless_;
    ViewerState state_;
    UiState ui_;
    std::optional<Session> sdl_;  // opened by run(), after the options are checked; closed
                                  // after the texture and the worker
    SDL_Renderer* sr_ = nullptr;
    FrameWorker worker_;
    SdlPtr<SDL_Texture> texture_;
    int texW_ = 0, texH_ = 0;
    const Frame* shown_ = nullptr;  // the worker's last finished frame, on screen now
    bool fresh_ = false;            // not uploaded yet
    double shownRenderMs_ = 0;
    FrameHistory history_;
    RunStats run_;
    CameraControl scriptStart_;
    int screenshots_ = 0;
    const Timer clock_;
    double last_ = 0;
    bool running_ = true;
    int arrived_ = 0;         // frames finished so far
    double lastArrival_ = 0;  // when the last one finished (s)
};

}  // namespace

int runViewer(ViewerOptions o) {
    return ViewerLoop(std::move(o)).run();
}

}  // namespace lucerna::viewer
