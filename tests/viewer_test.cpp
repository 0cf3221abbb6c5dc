// The viewer: its camera control and state without a window, and `lucerna view` run headless
// (SDL's dummy video driver, and a real X server under xvfb-run): the screenshot shows the
// scene and the overlay, and `lucerna render --settings` reproduces its frame exactly.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "camera_control.h"
#include "core/error.h"
#include "frame_worker.h"
#include "io/image_io.h"
#include "io/scene_loader.h"
#include "io/settings_json.h"
#include "render/renderer.h"
#include "viewer.h"
#include "viewer_state.h"

#include <SDL.h>

#include <nlohmann/json.hpp>

using namespace lucerna;
using namespace lucerna::viewer;

// LeakSanitizer (ASan builds) in this process: the display stack keeps allocations for the
// process's lifetime (tests/lsan_viewer.supp says the same for the `lucerna view` children).
extern "C" const char* __lsan_default_suppressions() {
    return "leak:libX11.so\nleak:libxcb.so\nleak:libSDL2\nleak:libdbus\nleak:libGLX\n"
           "leak:libGL.so\nleak:libEGL\nleak:libgallium\nleak:swrast_dri\nleak:libLLVM\n";
}

namespace {

constexpr float kHalfTurn = 3.14159265f;

Camera lookingDownMinusZ() {
    Camera c;
    c.eye = {0, 1, 5};
    c.target = {0, 1, 0};
    c.up = {0, 1, 0};
    return c;
}

void expectNear(Vec3f a, Vec3f b, float tol, const char* what) {
    EXPECT_NEAR(a.x, b.x, tol) << what;
    EXPECT_NEAR(a.y, b.y, tol) << what;
    EXPECT_NEAR(a.z, b.z, tol) << what;
}

const Bounds3f kBox{{-2, 0, -2}, {2, 2, 2}};

}  // namespace

TEST(CameraControl, ResetKeepsThePlacement) {
    CameraControl c;
    c.reset(lookingDownMinusZ(), kBox);
    const Camera cam = c.camera();
    expectNear(cam.eye, {0, 1, 5}, 1e-5f, "eye");
    expectNear(cam.target, {0, 1, 0}, 1e-4f, "target");
    EXPECT_NEAR(c.focus, 5.0f, 1e-5f);
}

TEST(CameraControl, FlyMovesAlongTheViewAndSideways) {
    CameraControl c;
    c.reset(lookingDownMinusZ(), kBox);
    c.mode = CameraControl::Mode::Fly;
    c.speed = 2;
    CameraInput in;
    in.dt = 0.5f;
    in.forward = true;
    c.update(in);
    expectNear(c.camera().eye, {0, 1, 4}, 1e-5f, "W: 2 u/s × 0.5 s forward (−z)");
    in.forward = false;
    in.right = true;
    c.update(in);
    expectNear(c.camera().eye, {1, 1, 4}, 1e-5f, "D: right is +x");
    in.right = false;
    in.up = true;
    in.fast = true;  // Ctrl ×4
    c.update(in);
    expectNear(c.camera().eye, {1, 5, 4}, 1e-5f, "E with Ctrl: up ×4");
    in.up = false, in.fast = false;
    in.down = true, in.slow = true;  // Shift ÷4
    c.update(in);
    expectNear(c.camera().eye, {1, 4.75f, 4}, 1e-5f, "Q with Shift: down ÷4");
    // The view direction did not change.
    expectNear(normalize(c.camera().target - c.camera().eye), {0, 0, -1}, 1e-5f, "direction");
}

TEST(CameraControl, FlyLookTurnsTheViewAboutTheEye) {
    CameraControl c;
    c.reset(lookingDownMinusZ(), kBox);
    c.mode = CameraControl::Mode::Fly;
    CameraInput in;
    in.lookDx = (kHalfTurn / 2) / CameraControl::kRadiansPerPixel;  // a quarter turn to the right
    c.update(in);
    expectNear(c.camera().eye, {0, 1, 5}, 1e-5f, "eye stays");
    expectNear(normalize(c.camera().target - c.camera().eye), {1, 0, 0}, 1e-4f, "now looks +x");
    in = {};
    in.lookDy = -10000;  // drag far up: pitch stops at 89°
    c.update(in);
    const Vec3f d = normalize(c.camera().target - c.camera().eye);
    EXPECT_NEAR(std::asin(d.y), CameraControl::kMaxPitch, 1e-4f);
    EXPECT_GT(length(cross(d, c.camera().up)), 0.01f) << "never parallel to up";
}

TEST(CameraControl, OrbitTurnsAboutTheTargetAndDollies) {
    CameraControl c;
    c.reset(lookingDownMinusZ(), kBox);
    c.mode = CameraControl::Mode::Orbit;
    CameraInput in;
    in.orbitDx =
        (kHalfTurn / 2) / CameraControl::kRadiansPerPixel;  // carry the eye a quarter right
    c.update(in);
    expectNear(c.camera().target, {0, 1, 0}, 1e-4f, "target stays");
    expectNear(c.camera().eye, {5, 1, 0}, 1e-4f, "eye went round to +x");
    in = {};
    in.wheel = 2;  // two notches in: 0.85² of the distance
    c.update(in);
    EXPECT_NEAR(length(c.camera().eye - c.camera().target), 5 * 0.85f * 0.85f, 1e-4f);
    expectNear(c.camera().target, {0, 1, 0}, 1e-4f, "dolly keeps the target");
}

TEST(CameraControl, OrbitModeLooksAboutTheEyeWithTheRightButton) {
    CameraControl c;
    c.reset(lookingDownMinusZ(), kBox);
    c.mode = CameraControl::Mode::Orbit;
    CameraInput in;
    in.lookDx = (kHalfTurn / 2) / CameraControl::kRadiansPerPixel;
    c.update(in);
    expectNear(c.camera().eye, {0, 1, 5}, 1e-5f, "eye stays");
    expectNear(normalize(c.camera().target - c.camera().eye), {1, 0, 0}, 1e-4f, "now looks +x");
}

TEST(CameraControl, FlyWheelScalesTheSpeed) {
    CameraControl c;
    c.reset(lookingDownMinusZ(), kBox);
    c.mode = CameraControl::Mode::Fly;
    const float before = c.speed;
    CameraInput in;
    in.wheel = 1;
    c.update(in);
    EXPECT_NEAR(c.speed, before * 1.25f, 1e-5f);
}

TEST(CameraControl, FrameFitsTheBoundsInTheView) {
    CameraControl c;
    Camera cam = lookingDownMinusZ();
    c.reset(cam, kBox);
    const Bounds3f b{{10, 10, 10}, {12, 13, 14}};
    c.frame(b, 16.0f / 9.0f);
    const Camera f = c.camera();
    expectNear(f.target, b.center(), 1e-4f, "target at the centre");
    // Every corner lies inside the view frustum.
    const Mat4f clip = f.clipFromWorld(16.0f / 9.0f);
    for (int i = 0; i < 8; ++i) {
        const Vec4f p = clip * Vec4f{b.corner(i).x, b.corner(i).y, b.corner(i).z, 1};
        ASSERT_GT(p.w, 0);
        EXPECT_LE(std::abs(p.x / p.w), 1.0f) << "corner " << i;
        EXPECT_LE(std::abs(p.y / p.w), 1.0f) << "corner " << i;
    }
}

TEST(CameraControl, AnyUpVector) {
    Camera cam;  // z up, the eye beside the target
    cam.up = {0, 0, 1};
    cam.eye = {5, 0, 1};
    cam.target = {0, 0, 1};
    CameraControl c;
    c.reset(cam, kBox);
    expectNear(c.camera().eye, cam.eye, 1e-5f, "eye");
    expectNear(c.camera().target, cam.target, 1e-4f, "target");
    CameraInput in;
    in.dt = 1;
    in.up = true;
    c.speed = 1;
    c.update(in);
    expectNear(c.camera().eye, {5, 0, 2}, 1e-5f, "up moves along +z");
}

namespace {

ViewerState atriumState(int lights) {
    LoadedScene loaded = loadScene("builtin:atrium");
    RenderSettings s;
    s.width = 160, s.height = 90;
    s.threads = 2;
    s.pipeline = PipelineKind::ForwardPlus;
    ViewerState state(std::move(loaded), "builtin:atrium", s);
    state.generated.enabled = lights > 0;
    state.generated.count = lights;
    return state;
}

}  // namespace

TEST(ViewerState, GeneratedLightsReplaceOrJoinTheScenesOwn) {
    ViewerState s = atriumState(64);
    const size_t own = loadScene("builtin:atrium").scene.lights.size();
    s.prepareFrame();
    EXPECT_EQ(s.scene().lights.size(), 64u);
    EXPECT_EQ(s.lightCount(), 64);
    s.generated.replaceSceneLights = false;
    s.prepareFrame();
    EXPECT_EQ(s.scene().lights.size(), 64u + own);
    s.generated.count = 16;  // changed parameters regenerate
    s.prepareFrame();
    EXPECT_EQ(s.scene().lights.size(), 16u + own);
    s.generated.enabled = false;
    s.prepareFrame();
    EXPECT_EQ(s.scene().lights.size(), own);
}

TEST(ViewerState, AnimationIsSeededAndMovesEveryPositionedLight) {
    ViewerState a = atriumState(32), b = atriumState(32);
    for (ViewerState* s : {&a, &b}) s->animation.enabled = true, s->time = 0;
    a.prepareFrame();
    const std::vector<Light> still = a.scene().lights;
    a.time = b.time = 1.5;
    a.prepareFrame();
    b.prepareFrame();
    ASSERT_EQ(a.scene().lights.size(), still.size());
    const Vec3f centre = a.bounds().center();
    for (size_t i = 0; i < still.size(); ++i) {
        const Vec3f p0 = std::get<PointLight>(still[i].shape).position;
        const Vec3f p1 = std::get<PointLight>(a.scene().lights[i].shape).position;
        EXPECT_EQ(p1, std::get<PointLight>(b.scene().lights[i].shape).position) << "seeded";
        EXPECT_GT(length(p1 - p0), 1e-3f) << "light " << i << " moved";
        // Orbits about the vertical through the centre: height and radius are kept.
        EXPECT_NEAR(p1.y, p0.y, 1e-4f);
        const float r0 = std::hypot(p0.x - centre.x, p0.z - centre.z);
        EXPECT_NEAR(std::hypot(p1.x - centre.x, p1.z - centre.z), r0, 1e-3f * (1 + r0));
    }
}

TEST(ViewerState, EditsReachTheFrame) {
    ViewerState s = atriumState(0);
    ASSERT_GT(s.lightCount(), 0);
    s.light(0).intensity = 3.5f;
    s.fog().mode = Fog::Mode::Linear;
    s.prepareFrame();
    EXPECT_EQ(s.scene().lights[0].intensity, 3.5f);
    EXPECT_EQ(s.scene().fog.mode, Fog::Mode::Linear);
}

// What a screenshot's JSON records renders, through `applySavedView` on a freshly loaded
// scene, the very same image: moved camera, generated and animated lights, edited light, fog.
TEST(ViewerState, SavedViewReproducesTheFrameExactly) {
    ViewerState s = atriumState(48);
    s.settings.shadows = ShadowTechnique::Map;
    s.settings.shadowOptions.mapSize = 256;
    s.animation.enabled = true;
    s.time = 0.7;
    CameraInput in;
    in.orbitDx = 80, in.orbitDy = -20, in.wheel = 1;
    s.camera.update(in);
    s.prepareFrame();  // generates the lights
    s.light(3).intensity = 4;
    s.fog().mode = Fog::Mode::Exponential;
    s.fog().density = 0.03f;
    const RenderSettings& rs = s.prepareFrame();
    Renderer renderer(2);
    const Frame shown = renderer.render(s.scene(), rs);

    const std::string json = savedViewToJson(s.savedView());
    const SavedView back = parseSavedViewJson(json, "view.json");
    LoadedScene fresh = loadScene(back.scene);
    RenderSettings settings;
    applySavedView(back, fresh.scene, settings);
    const Frame again = Renderer(2).render(fresh.scene, settings);
    ASSERT_EQ(again.image.width(), shown.image.width());
    ASSERT_EQ(again.image.height(), shown.image.height());
    size_t differ = 0;
    for (size_t i = 0; i < shown.image.pixels().size(); ++i)
        for (int c = 0; c < 4; ++c)
            differ += shown.image.pixels()[i][c] != again.image.pixels()[i][c];
    EXPECT_EQ(differ, 0u);
    // And it is not the unedited scene's image.
    LoadedScene plain = loadScene("builtin:atrium");
    RenderSettings ps = settings;
    ps.camera = -1;
    const Frame other = Renderer(2).render(plain.scene, ps);
    size_t changed = 0;
    for (size_t i = 0; i < other.image.pixels().size(); ++i)
        changed += other.image.pixels()[i].x != shown.image.pixels()[i].x;
    EXPECT_GT(changed, other.image.pixels().size() / 10);
}

// ---------------------------------------------------------------------------------------------
// `lucerna view` itself, headless.

#ifdef LUCERNA_CLI
namespace {

namespace fs = std::filesystem;

// The display stack's own allocations are not Lucerna's leaks (ASan builds).
const std::string kLsan = "LSAN_OPTIONS=suppressions=" LUCERNA_TEST_DATA "/../lsan_viewer.supp ";

// The running test's command log: ctest runs the tests in parallel, a process each, so each
// writes its own.
std::string logPath() {
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    return std::string(LUCERNA_TEST_OUTPUT) + "/viewer_" + test->test_suite_name() + "." +
           test->name() + ".log";
}

int run(const std::string& command) {
    const int status = std::system((kLsan + command + " > " + logPath() + " 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string readText(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::string text;
    char buffer[4096];
    while (f.read(buffer, sizeof buffer) || f.gcount() > 0) text.append(buffer, size_t(f.gcount()));
    return text;
}

// Runs `lucerna view` under `prefix` (an environment or xvfb-run) and checks its screenshot.
void checkHeadlessRun(const std::string& prefix, const std::string& name) {
    const fs::path dir = fs::path(LUCERNA_TEST_OUTPUT) / ("viewer_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string shot = (dir / "shot.png").string();
    // 960×540: the window is the render size, so the texture is shown 1:1.
    const std::string cmd = kLsan + prefix +
                            " " LUCERNA_CLI
                            " view builtin:demo --size 960x540 --threads 2 "
                            "--frames 6 --animate --shadows map --shadow-map-size 512 "
                            "--screenshot " +
                            shot + " --stats json > " + (dir / "stats.json").string();
    ASSERT_EQ(std::system(cmd.c_str()) == 0 ? 0 : 1, 0) << cmd << "\n"
                                                        << readText((dir / "stats.json").string());
    const std::string stats = readText((dir / "stats.json").string());
    EXPECT_NE(stats.find("\"fps_median\""), std::string::npos) << stats;
    EXPECT_NE(stats.find("\"passes_median_ms\""), std::string::npos) << stats;

    const Image window = readImage(shot, false);
    const Image frame = readImage((dir / "shot.frame.png").string(), false);
    ASSERT_EQ(window.width(), 960);
    ASSERT_EQ(window.height(), 540);
    ASSERT_EQ(frame.width(), 960);
    ASSERT_EQ(frame.height(), 540);
    const Image frameBytes = readImage((dir / "shot.frame.png").string(), /*srgb=*/false);

    // The scene: the frame has many colours (not a blank image), and the window shows it where
    // no panel covers it (the bottom-left corner: the stats overlay is at the top left, the
    // controls at the right), pixel for pixel.
    std::set<uint32_t> colours;
    for (const Vec4f& p : frameBytes.pixels())
        colours.insert(uint32_t(p.x * 255 + 0.5f) | uint32_t(p.y * 255 + 0.5f) << 8 |
                       uint32_t(p.z * 255 + 0.5f) << 16);
    EXPECT_GT(colours.size(), 500u);
    size_t same = 0, total = 0;
    for (int y = 440; y < 540; ++y)
        for (int x = 0; x < 300; ++x, ++total) {
            const Vec4f a = window.at(x, y), b = frameBytes.at(x, y);
            same += std::abs(a.x - b.x) <= 1.5f / 255 && std::abs(a.y - b.y) <= 1.5f / 255 &&
                    std::abs(a.z - b.z) <= 1.5f / 255;
        }
    EXPECT_GE(same, total * 999 / 1000) << "the scene is shown where no panel covers it";

    // The overlay: where the stats window is (top left) the window differs from the frame, with
    // light text on a darkened background.
    size_t darker = 0, text = 0, region = 0;
    for (int y = 12; y < 40; ++y)
        for (int x = 12; x < 300; ++x, ++region) {
            const Vec4f a = window.at(x, y), b = frameBytes.at(x, y);
            const float la = a.x + a.y + a.z, lb = b.x + b.y + b.z;
            darker += la < lb - 0.02f;
            text += la > 2.4f && la > lb + 0.3f;
        }
    EXPECT_GT(darker, region / 4) << "the overlay's background";
    EXPECT_GT(text, 40u) << "the overlay's text";

    // `lucerna render --settings` reproduces the frame exactly.
    const std::string again = (dir / "again.png").string();
    ASSERT_EQ(
        run(LUCERNA_CLI " render --settings " + (dir / "shot.json").string() + " -o " + again), 0)
        << readText(logPath());
    const Image re = readImage(again, false);
    ASSERT_EQ(re.width(), 960);
    ASSERT_EQ(re.height(), 540);
    size_t differ = 0;
    for (size_t i = 0; i < re.pixels().size(); ++i)
        differ += !(re.pixels()[i] == frameBytes.pixels()[i]);
    EXPECT_EQ(differ, 0u) << "render --settings differs from the viewer's frame";
}

}  // namespace

TEST(ViewerHeadless, DummyVideoDriverScreenshot) {
    checkHeadlessRun("SDL_VIDEODRIVER=dummy", "dummy");
}

TEST(ViewerHeadless, XvfbScreenshot) {
#ifdef LUCERNA_XVFB_RUN
    // Leak checking off for this child: X11's dlopen'ed modules leak into frames LSan cannot
    // name (so cannot suppress); the dummy-driver run checks the viewer's own code for leaks.
    checkHeadlessRun(
        "ASAN_OPTIONS=detect_leaks=0 " LUCERNA_XVFB_RUN " -a -s '-screen 0 1280x800x24'", "xvfb");
#else
    GTEST_SKIP() << "xvfb-run not found at configure time (apt-get install xvfb)";
#endif
}

// A saved view opens the viewer on its own scene, camera and lights, and its next screenshot
// records that scene (not the default one).
TEST(ViewerHeadless, StartsFromASavedView) {
    const fs::path dir = fs::path(LUCERNA_TEST_OUTPUT) / "viewer_saved";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string first = (dir / "first.png").string(), second = (dir / "second.png").string();
    ASSERT_EQ(
        run("SDL_VIDEODRIVER=dummy " LUCERNA_CLI " view builtin:cube --size 160x90 --frames 2 "
            "--lights 8 --panels none --screenshot " +
            first),
        0)
        << readText(logPath());
    ASSERT_EQ(
        run("SDL_VIDEODRIVER=dummy " LUCERNA_CLI " view --settings " +
            (dir / "first.json").string() + " --frames 1 --panels none --screenshot " + second),
        0)
        << readText(logPath());
    const SavedView a = loadSavedView((dir / "first.json").string());
    const SavedView b = loadSavedView((dir / "second.json").string());
    EXPECT_EQ(a.scene, "builtin:cube");
    EXPECT_EQ(b.scene, "builtin:cube");
    ASSERT_TRUE(a.lights && b.lights);
    EXPECT_EQ(b.lights->size(), 8u);
    EXPECT_EQ(b.settings.width, 160);
}

namespace {

// `lucerna view ARGS --frames 3 --stats json` under SDL's dummy driver (with `env` before it):
// the run's statistics.
nlohmann::json headlessStats(const std::string& args, const std::string& env = "") {
    const std::string out = logPath() + ".json";
    const std::string command = kLsan + "SDL_VIDEODRIVER=dummy " + env + " " LUCERNA_CLI " view " +
                                args + " --threads 2 --frames 3 --stats json > " + out + " 2> " +
                                logPath();
    const int status = std::system(command.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command << "\n"
                                                               << readText(logPath());
    try {
        return nlohmann::json::parse(readText(out));
    } catch (const std::exception& e) {
        ADD_FAILURE() << e.what() << "\n" << readText(out);
        return {};
    }
}

double rectArea(const nlohmann::json& r) {
    return r.at(2).get<double>() * r.at(3).get<double>();
}

}  // namespace

// The panels follow the window: at 960×540 the controls cover under 26 % of it and the stats
// overlay under 22 %, in DejaVu Sans of 15 px; at 1920×1080 the text is twice as tall and the
// controls at most 26 % of the width.
TEST(ViewerHeadless, PanelsScaleWithTheWindow) {
    const nlohmann::json small = headlessStats("builtin:demo --size 960x540");
    ASSERT_TRUE(small.contains("ui")) << small.dump();
    const nlohmann::json& ui = small["ui"];
    EXPECT_NE(ui["font"].get<std::string>().find("DejaVuSans"), std::string::npos) << ui.dump();
    EXPECT_EQ(ui["font_px"].get<double>(), 15.0);
    const double window = 960.0 * 540.0;
    EXPECT_LT(rectArea(ui["controls"]), 0.26 * window) << ui.dump();
    EXPECT_GT(rectArea(ui["controls"]), 0.05 * window) << ui.dump();  // drawn at all
    EXPECT_LT(rectArea(ui["stats"]), 0.22 * window) << ui.dump();
    EXPECT_GT(rectArea(ui["stats"]), 0.02 * window) << ui.dump();

    const nlohmann::json large = headlessStats("builtin:demo --size 1920x1080");
    const nlohmann::json& big = large["ui"];
    EXPECT_EQ(big["font_px"].get<double>(), 30.0) << big.dump();
    EXPECT_LE(big["controls"][2].get<double>(), 0.26 * 1920 + 1) << big.dump();
    EXPECT_GT(big["controls"][2].get<double>(), 1.8 * ui["controls"][2].get<double>())
        << "the panel grows with its text";
}

// Without its font file the viewer runs on Dear ImGui's built-in font, scaled.
TEST(ViewerHeadless, MissingFontFallsBackToTheBuiltInOne) {
    const nlohmann::json s =
        headlessStats("builtin:cube --size 960x540", "LUCERNA_VIEWER_FONT=/no/such/font.ttf");
    ASSERT_TRUE(s.contains("ui")) << s.dump();
    EXPECT_NE(s["ui"]["font"].get<std::string>().find("default"), std::string::npos) << s.dump();
    EXPECT_LT(rectArea(s["ui"]["controls"]), 0.26 * 960 * 540) << s.dump();
}

// The light heat map draws the same opaque triangles as the lit view (its depth pre-pass is
// its only pass): the overlay's and the JSON's counts are the lit view's, not zero.
TEST(ViewerHeadless, HeatmapCountsTheTrianglesOfTheLitView) {
    for (const char* pipeline : {"forward-plus", "clustered"}) {
        const std::string args =
            std::string("builtin:cube --size 320x180 --panels stats --pipeline ") + pipeline;
        const nlohmann::json lit = headlessStats(args);
        const nlohmann::json heat = headlessStats(args + " --view light-heatmap");
        ASSERT_TRUE(lit.contains("triangles_in") && heat.contains("triangles_in"))
            << lit.dump() << heat.dump();
        EXPECT_GT(heat["triangles_in"].get<size_t>(), 0u) << pipeline;
        EXPECT_GT(heat["triangles_rasterized"].get<size_t>(), 0u) << pipeline;
        EXPECT_EQ(heat["triangles_in"], lit["triangles_in"]) << pipeline;
        EXPECT_EQ(heat["triangles_rasterized"], lit["triangles_rasterized"]) << pipeline;
    }
}

// The ray-traced methods render progressively: the same view again adds samples (1, then
// passes that grow) up to the settings' count, and the finished image is, bit for bit, the
// one-shot render of that many samples; a change starts over at one sample.
TEST(FrameWorker, RayTracedMethodsConvergeToTheOneShotImage) {
    const Scene scene = loadScene("builtin:spheres").scene;
    SavedView view;
    view.scene = "builtin:spheres";
    view.settings.width = 64;
    view.settings.height = 36;
    view.settings.threads = 2;
    view.settings.method = RenderMethod::Distributed;
    view.settings.trace.spp = 8;
    view.camera = scene.cameras[0];
    FrameWorker worker(scene);
    std::vector<int64_t> samples;
    Image last;
    for (int i = 0; i < 8; ++i) {
        worker.submit(view);
        double ms = 0;
        const Frame& f = worker.wait(ms);
        samples.push_back(f.stats.samplesPerPixel);
        last = f.image;
    }
    EXPECT_EQ(samples.front(), 1);
    for (size_t i = 1; i < samples.size(); ++i) EXPECT_GE(samples[i], samples[i - 1]);
    EXPECT_EQ(samples.back(), 8);
    Renderer renderer(2);
    Scene copy = scene;
    RenderSettings oneShot = view.settings;
    const Image expected = renderer.render(copy, oneShot).image;
    ASSERT_EQ(expected.pixels().size(), last.pixels().size());
    for (size_t i = 0; i < expected.pixels().size(); ++i)
        for (int c = 0; c < 3; ++c) ASSERT_EQ(expected.pixels()[i][c], last.pixels()[i][c]) << i;
    // A moved camera: one sample again.
    view.camera->eye = view.camera->eye + Vec3f{0.1f, 0, 0};
    worker.submit(view);
    double ms = 0;
    EXPECT_EQ(worker.wait(ms).stats.samplesPerPixel, 1);
}

// Interactive, where no one can see the window (SDL's offscreen or dummy driver, xvfb-run's X
// server), the viewer would run forever: it refuses at once, saying how to get a window or a
// headless screenshot. With --frames the same drivers run and end by themselves (above).
TEST(ViewerInteractive, RefusesAWindowNoOneCanSee) {
    // Leak checking off where SDL loads a platform's libraries (offscreen: EGL; xvfb: X11), as
    // for the xvfb screenshot above; the dummy run checks the refusal path for leaks.
    std::vector<std::string> prefixes = {"ASAN_OPTIONS=detect_leaks=0 SDL_VIDEODRIVER=offscreen ",
                                         "SDL_VIDEODRIVER=dummy "};
#ifdef LUCERNA_XVFB_RUN
    prefixes.push_back("ASAN_OPTIONS=detect_leaks=0 " LUCERNA_XVFB_RUN " -a ");
#endif
    for (const std::string& prefix : prefixes) {
        SCOPED_TRACE(prefix);
        const auto start = std::chrono::steady_clock::now();
        // timeout: a viewer that does not refuse is stopped (exit 124) instead of running on.
        EXPECT_EQ(run(prefix + "timeout -s TERM 60 " LUCERNA_CLI " view builtin:cube"), 1);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const std::string log = readText(logPath());
        EXPECT_NE(log.find("no window anyone can see"), std::string::npos) << log;
        EXPECT_NE(log.find("--frames N --screenshot"), std::string::npos) << log;
        // Within seconds (xvfb-run's server start and an ASan build included), not never.
        EXPECT_LT(seconds, 20.0) << log;
    }
}

// The interactive loop (frames rendered asynchronously, panels at ~60 Hz) runs until the
// window is closed: SIGTERM becomes SDL_QUIT, and the run's statistics are still printed.
TEST(ViewerInteractive, RunsUntilQuitAndReports) {
    const int rc = run("SDL_VIDEODRIVER=dummy timeout -s TERM 8 " LUCERNA_CLI
                       " view builtin:demo --size 320x180 --threads 2 --animate --stats json "
                       "--any-display");
    EXPECT_EQ(rc, 124) << "timeout's code: the viewer ran until it was told to quit";
    const std::string stats = readText(logPath());
    const size_t at = stats.find("\"frames\":");
    ASSERT_NE(at, std::string::npos) << stats;
    // At least one frame shown: an ASan build on a loaded machine may take seconds to start.
    EXPECT_GE(std::atoi(stats.c_str() + at + 9), 1) << stats;
}

// The window driven by events, as a user drives it: a left drag orbits the camera (away from
// the panels), F12 writes a numbered screenshot of what is shown, closing the window ends the
// loop. Runs in-process under SDL's dummy driver.
TEST(ViewerInteractive, EventsOrbitScreenshotAndQuit) {
    const fs::path dir = fs::path(LUCERNA_TEST_OUTPUT) / "viewer_events";
    fs::remove_all(dir);
    fs::create_directories(dir);
    setenv("SDL_VIDEODRIVER", "dummy", 1);
    ViewerOptions o;
    o.source = "builtin:demo";
    o.scene = loadScene(o.source);
    o.settings.width = 960, o.settings.height = 540;  // room beside the panels
    o.settings.threads = 2;
    o.screenshotDir = dir.string();
    const Camera start = o.scene.scene.cameras[size_t(o.scene.scene.activeCamera)];
    bool screenshotPushed = false;
    int shownAfterDrag = -1;
    o.script = [&](int i, int shown) {
        SDL_Event e{};
        if (i == 5) shownAfterDrag = shown;
        if (i < 5) {  // a drag of 5 × 40 px to the right with the left button held
            e.type = SDL_MOUSEMOTION;
            e.motion.state = SDL_BUTTON_LMASK;
            e.motion.x = 20, e.motion.y = 520, e.motion.xrel = 40;  // bottom left: no panel
            SDL_PushEvent(&e);
        } else if (!screenshotPushed && shown >= shownAfterDrag + 2) {
            // Two frames later than the drag's end: the second was started after it.
            e.type = SDL_KEYDOWN;
            e.key.keysym.sym = SDLK_F12;
            e.key.keysym.scancode = SDL_SCANCODE_F12;
            SDL_PushEvent(&e);
            screenshotPushed = true;
        } else if (fs::exists(dir / "lucerna-0001.json") || i > 6000) {  // ≥ 96 s: give up
            e.type = SDL_QUIT;
            SDL_PushEvent(&e);
        }
    };
    EXPECT_EQ(runViewer(std::move(o)), 0);
    ASSERT_TRUE(fs::exists(dir / "lucerna-0001.png"));
    ASSERT_TRUE(fs::exists(dir / "lucerna-0001.frame.png"));
    const SavedView v = loadSavedView((dir / "lucerna-0001.json").string());
    ASSERT_TRUE(v.camera.has_value());
    // Orbited: the same target and distance, the eye carried 200 px × 0.005 rad = 1 rad round.
    expectNear(v.camera->target, start.target, 1e-3f, "target");
    EXPECT_NEAR(length(v.camera->eye - v.camera->target), length(start.eye - start.target), 1e-3f);
    const Vec3f a = normalize(start.eye - start.target),
                b = normalize(v.camera->eye - v.camera->target);
    const float flatA = std::hypot(a.x, a.z), flatB = std::hypot(b.x, b.z);
    const float turned =
        std::acos(std::clamp((a.x * b.x + a.z * b.z) / (flatA * flatB), -1.0f, 1.0f));
    EXPECT_NEAR(turned, 200 * CameraControl::kRadiansPerPixel, 1e-3f);
    // The frame written is the one the JSON describes.
    LoadedScene again = loadScene(v.scene);
    RenderSettings settings;
    applySavedView(v, again.scene, settings);
    const Frame f = Renderer(2).render(again.scene, settings);
    const Image shot = readImage((dir / "lucerna-0001.frame.png").string(), false);
    EXPECT_EQ(encode8(f.image, f.encoding), encode8(shot, Encoding::Linear));
}

TEST(ViewerHeadless, BadOptionsFailBeforeAWindowOpens) {
    EXPECT_EQ(run("SDL_VIDEODRIVER=dummy " LUCERNA_CLI
                  " view builtin:demo --frames 2 --pipeline deferred "
                  "--shading gouraud"),
              2);
    EXPECT_NE(readText(logPath()).find("shading phong"), std::string::npos);
    EXPECT_EQ(
        run("SDL_VIDEODRIVER=dummy " LUCERNA_CLI " view builtin:demo --frames 2 --light-range 3,1"),
        2);
    EXPECT_EQ(run("SDL_VIDEODRIVER=dummy " LUCERNA_CLI " view builtin:demo --frames -1"), 2);
}
#endif
