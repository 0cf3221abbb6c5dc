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
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "controls.h"
#include "frame_worker.h"
#include "core/statistics.h"
#include "core/error.h"
#include "core/timer.h"
#include "io/image_io.h"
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
            fail("cannot start SDL's video: {} (no display? run under xvfb-run, or set "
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
    Image image(w, h);
    for (size_t i = 0; i < image.pixels().size(); ++i)
        image.pixels()[i] = {bytes[4 * i] / 255.0f, bytes[4 * i + 1] / 255.0f,
                             bytes[4 * i + 2] / 255.0f, 1.0f};
    writePng(path, image, Encoding::Linear);  // the bytes as they are
}


// The run's figures for `--stats json`; the first frame (caches, page faults) is left out.
struct RunStats {
    std::vector<double> loopMs, renderMs, uploadMs, uiMs, presentMs;
    std::map<std::string, std::vector<double>> passMs;
    std::vector<std::string> passOrder;
    void add(double loop, double render, const FrameStats& s) {
        loopMs.push_back(loop);
        renderMs.push_back(render);
        for (const auto& [name, ms] : s.passes) {
            auto [it, added] = passMs.try_emplace(name);
            if (added) passOrder.push_back(name);
            it->second.push_back(ms);
        }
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

}  // namespace

int runViewer(ViewerOptions o) {
    // The CLI's fog options become the scene's fog, which the panel edits.
    o.scene.scene.fog = o.settings.fog.appliedTo(o.scene.scene.fog);
    o.settings.fog = {};
    const bool headless = o.frames > 0;
    ViewerState state(std::move(o.scene), o.source, o.settings);
    state.generated = o.generated;
    state.animation = o.animation;
    state.camera.mode = o.orbit ? CameraControl::Mode::Orbit : CameraControl::Mode::Fly;
    UiState ui;
    ui.panels = o.panels;
    ui.followWindow = o.followWindow;
    ui.renderScale = std::clamp(o.renderScale, 0.05f, 1.0f);
    ui.sceneCamera = o.settings.camera >= 0 ? o.settings.camera : state.scene().activeCamera;
    state.prepareFrame().validate();  // bad options fail before a window opens

    Session sdl;
    const int winW = o.windowWidth > 0 ? o.windowWidth : o.settings.width;
    const int winH = o.windowHeight > 0 ? o.windowHeight : o.settings.height;
    sdl.window.reset(SDL_CreateWindow(fmt::format("Lucerna: {}", o.source).c_str(),
                                      SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, winW, winH,
                                      SDL_WINDOW_RESIZABLE | SDL_WINDOW_ALLOW_HIGHDPI));
    if (!sdl.window) fail("cannot open a {}x{} window: {}", winW, winH, SDL_GetError());
    SDL_SetHint(SDL_HINT_RENDER_SCALE_QUALITY, "linear");
    // SDL's software renderer unless SDL_RENDER_DRIVER says otherwise: on machines without a
    // GPU the OpenGL one runs on Mesa's llvmpipe, which took ~18 ms a frame to present the
    // texture and the panels under Xvfb against ~5 ms.
    SDL_SetHintWithPriority(SDL_HINT_RENDER_DRIVER, "software", SDL_HINT_DEFAULT);
    SDL_SetHint(SDL_HINT_RENDER_BATCHING, "1");  // off by default once a driver is named
    sdl.renderer.reset(SDL_CreateRenderer(sdl.window.get(), -1, o.vsync ? SDL_RENDERER_PRESENTVSYNC : 0));
    if (!sdl.renderer) fail("cannot create an SDL renderer: {}", SDL_GetError());
    SDL_Renderer* sr = sdl.renderer.get();

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the working folder
    ImGui::StyleColorsDark();
    ImGui_ImplSDL2_InitForSDLRenderer(sdl.window.get());
    ImGui_ImplSDLRenderer_Init(sr);
    sdl.imgui = true;

    FrameWorker worker(state.scene());
    SdlPtr<SDL_Texture> texture;
    int texW = 0, texH = 0;
    const Frame* shown = nullptr;  // the worker's last finished frame, on screen now
    bool fresh = false;            // not uploaded yet
    double shownRenderMs = 0;
    FrameHistory history;
    RunStats run;
    // Headless: the camera swings ±20° about its target, back at the start on the last frame.
    const CameraControl scriptStart = state.camera;
    int screenshots = 0;
    const Timer clock;
    double last = 0;
    bool running = true;
    // Headless, in lockstep: iteration i submits frame i, shows frame i − 1 while it renders,
    // then waits for it; the extra last iteration only shows (and screenshots) frame N − 1.
    // Interactive: a frame is submitted whenever the worker is free and shown when it is done,
    // while the panels and the camera run at up to ~60 Hz, so a slow frame (thousands of large
    // lights) never freezes the controls.
    const int iterations = headless ? o.frames + 1 : std::numeric_limits<int>::max();
    int arrived = 0;          // frames finished so far
    double lastArrival = 0;   // when the last one finished (s)
    for (int i = 0; running && i < iterations; ++i) {
        const double now = clock.elapsedMs() / 1000.0;
        const float dt = headless ? 1.0f / 60.0f : float(std::min(now - last, 0.25));
        last = now;

        if (o.script) o.script(i, arrived);
        // Events: the panels first, the camera gets what they do not want.
        ImGuiIO& io = ImGui::GetIO();
        CameraInput input;
        input.dt = dt;
        SDL_Event e;
        while (SDL_PollEvent(&e)) {
            ImGui_ImplSDL2_ProcessEvent(&e);
            if (e.type == SDL_QUIT) running = false;
            if (e.type == SDL_WINDOWEVENT && e.window.event == SDL_WINDOWEVENT_CLOSE) running = false;
            if (e.type == SDL_KEYDOWN && !e.key.repeat) {
                const SDL_Keycode k = e.key.keysym.sym;
                if (k == SDLK_F12) ui.requestScreenshot = true;
                if (!io.WantCaptureKeyboard) {
                    if (k == SDLK_ESCAPE) running = false;
                    if (k == SDLK_TAB) ui.panels = UiState::Panels((int(ui.panels) + 1) % 3);
                    if (k == SDLK_f) ui.requestFrameScene = true;
                }
            }
            if (e.type == SDL_MOUSEMOTION && !io.WantCaptureMouse) {
                const bool leftDrag = e.motion.state & SDL_BUTTON_LMASK;
                const bool rightDrag = e.motion.state & SDL_BUTTON_RMASK;
                if (rightDrag || (leftDrag && state.camera.mode == CameraControl::Mode::Fly))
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

        int outW = 0, outH = 0;
        SDL_GetRendererOutputSize(sr, &outW, &outH);
        if (ui.requestCamera) state.useSceneCamera(ui.sceneCamera), ui.requestCamera = false;
        if (ui.requestFrameScene) {
            state.camera.frame(state.bounds(), float(state.settings.width) / float(state.settings.height));
            ui.requestFrameScene = false;
        }
        if (headless) {
            state.camera = scriptStart;
            state.camera.mode = CameraControl::Mode::Orbit;
            state.camera.turn(0.35f * std::sin(6.2831853f * float(i + 1) / float(o.frames)), 0.0f);
        } else {
            state.camera.update(input);
        }
        if (state.animation.enabled) state.time += dt;
        if (ui.followWindow && outW > 0 && outH > 0) {
            state.settings.width = std::max(16, int(float(outW) * ui.renderScale));
            state.settings.height = std::max(16, int(float(outH) * ui.renderScale));
        }

        // Starts a frame from the state as it is now (a bad combination of settings keeps the
        // last good frame on screen and says why).
        const auto submit = [&] {
            const RenderSettings& rs = state.prepareFrame();
            try {
                rs.validate();
                worker.submit(state.savedView());
                ui.error.clear();
                return true;
            } catch (const Error& err) {
                if (headless) throw;
                ui.error = err.what();
                return false;
            }
        };
        bool submitted = false;
        if (headless ? i < o.frames : !worker.busy()) submitted = submit();
        // Frame i − 1 is shown meanwhile.
        const Timer uploadTimer;
        if (shown && fresh) {
            const Frame& frame = *shown;
            if (!texture || texW != frame.image.width() || texH != frame.image.height()) {
                texW = frame.image.width(), texH = frame.image.height();
                texture.reset(SDL_CreateTexture(sr, SDL_PIXELFORMAT_RGBA32,
                                                SDL_TEXTUREACCESS_STREAMING, texW, texH));
                if (!texture) fail("cannot create a {}x{} texture: {}", texW, texH, SDL_GetError());
            }
            upload(texture.get(), frame);
            fresh = false;
        }
        const double uploadMs = uploadTimer.elapsedMs();
        const Timer uiTimer;

        ImGui_ImplSDLRenderer_NewFrame();
        ImGui_ImplSDL2_NewFrame();
        ImGui::NewFrame();
        if (ui.panels == UiState::Panels::All) drawControls(state, ui);
        if (ui.panels != UiState::Panels::None)
            drawStats(state, OverlayInfo{shown ? &shown->stats : nullptr, &history, outW, outH});
        ImGui::Render();
        SDL_SetRenderDrawColor(sr, 0, 0, 0, 255);
        SDL_RenderClear(sr);
        if (texture && outW > 0 && outH > 0) {
            // Scaled to the window, aspect kept (letterboxed).
            const float scale = std::min(float(outW) / float(texW), float(outH) / float(texH));
            const int w = std::max(1, int(std::lround(float(texW) * scale)));
            const int h = std::max(1, int(std::lround(float(texH) * scale)));
            const SDL_Rect dst{(outW - w) / 2, (outH - h) / 2, w, h};
            SDL_RenderCopy(sr, texture.get(), nullptr, &dst);
        }
        ImGui_ImplSDLRenderer_RenderDrawData(ImGui::GetDrawData());
        const double uiMs = uiTimer.elapsedMs();

        const bool lastFrame = headless && i == o.frames;
        if (shown && (ui.requestScreenshot || (lastFrame && !o.screenshot.empty()))) {
            std::string path = lastFrame && !o.screenshot.empty()
                                   ? o.screenshot
                                   : fmt::format("{}/lucerna-{:04d}.png", o.screenshotDir, ++screenshots);
            try {
                const std::string base = withoutPng(path);
                writeImage(base + ".frame.png", shown->image, shown->encoding);
                saveSavedView(base + ".json", worker.frameView());
                writeWindow(sr, path);
                ui.lastSaved = "wrote " + path + " (+ .frame.png, .json)";
            } catch (const Error& err) {
                if (headless) throw;
                ui.lastSaved = err.what();
            }
            ui.requestScreenshot = false;
        }
        const Timer presentTimer;
        SDL_RenderPresent(sr);
        const double presentMs = presentTimer.elapsedMs();

        // Frame i is done (headless); interactive: the panels wait out the rest of ~16 ms for
        // the frame in flight rather than take the render's cores, and the next frame starts
        // as soon as one is collected.
        const double budgetMs = 16.0 - (clock.elapsedMs() - now * 1000.0);
        bool done = false;
        if (headless ? submitted : worker.waitReady(std::max(budgetMs, 0.0))) {
            try {
                shown = &worker.wait(shownRenderMs);
                fresh = done = true;
            } catch (const Error& err) {
                if (headless) throw;
                ui.error = err.what();
            }
            if (!headless) submit();
        }
        if (!done) continue;
        const double t = clock.elapsedMs() / 1000.0;
        const double intervalMs = arrived == 0 ? shownRenderMs : (t - lastArrival) * 1000.0;
        lastArrival = t;
        history.add(FrameSample{t, intervalMs, shownRenderMs, shown->stats.passes});
        // Statistics from the third frame: the first built the caches, the second's interval
        // holds the first's start-up.
        if (++arrived >= 3) {
            run.add(intervalMs, shownRenderMs, shown->stats);
            run.uploadMs.push_back(uploadMs), run.uiMs.push_back(uiMs), run.presentMs.push_back(presentMs);
        }
    }

    if (o.statsJson) {
        nlohmann::ordered_json j;
        j["scene"] = o.source;
        j["frames"] = arrived;
        j["measured_frames"] = run.loopMs.size();
        j["width"] = state.settings.width;
        j["height"] = state.settings.height;
        int outW = 0, outH = 0;
        SDL_GetRendererOutputSize(sr, &outW, &outH);
        j["window_width"] = outW;
        j["window_height"] = outH;
        SDL_RendererInfo info{};
        SDL_GetRendererInfo(sr, &info);
        j["sdl_video_driver"] = SDL_GetCurrentVideoDriver() ? SDL_GetCurrentVideoDriver() : "";
        j["sdl_renderer"] = info.name ? info.name : "";
        j["pipeline"] = toString(state.settings.pipeline);
        j["shading"] = toString(state.settings.shading);
        j["shadows"] = toString(state.settings.shadows);
        j["view"] = toString(state.settings.view);
        j["lights"] = state.scene().lights.size();
        const double loopMedian = median(run.loopMs);
        j["fps_median"] = loopMedian > 0 ? 1000.0 / loopMedian : 0.0;
        double total = 0;
        for (double ms : run.loopMs) total += ms;
        j["fps_mean"] = total > 0 ? 1000.0 * double(run.loopMs.size()) / total : 0.0;
        j["frame_ms"] = {{"median", loopMedian}, {"p90", percentile(run.loopMs, 90)},
                         {"min", percentile(run.loopMs, 0)}, {"max", percentile(run.loopMs, 100)}};
        j["render_ms"] = {{"median", median(run.renderMs)}, {"p90", percentile(run.renderMs, 90)}};
        // Showing the previous frame while the next renders (medians): the texture upload
        // (encoding included), the panels (ImGui, drawing the texture and the panels), the
        // present.
        j["display_ms"] = {{"upload", median(run.uploadMs)},
                           {"ui_and_draw", median(run.uiMs)}, {"present", median(run.presentMs)}};
        nlohmann::ordered_json passes = nlohmann::ordered_json::object();
        for (const std::string& name : run.passOrder) passes[name] = median(run.passMs[name]);
        j["passes_median_ms"] = passes;
        if (shown) {
            const FrameStats& s = shown->stats;
            j["triangles_in"] = s.trianglesIn;
            j["triangles_rasterized"] = s.trianglesRasterized;
            if (!s.lightListCell.empty())
                j["light_lists"] = {{"cell", s.lightListCell}, {"cells", s.lightListCells},
                                    {"mean_lights", s.lightsPerCellMean},
                                    {"max_lights", s.lightsPerCellMax}};
            j["threads"] = s.threads;
        }
        j["simd"] = simd::targetName();
        fmt::print("{}\n", j.dump());
    }
    return 0;
}

}  // namespace lucerna::viewer
