#include "controls.h"

#include <imgui.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <type_traits>
#include <variant>

#include "scene/settings_schema.h"
#include "shadows/shadows.h"
#include "simd/simd.h"

namespace lucerna::viewer {

void FrameHistory::add(FrameSample sample) {
    constexpr double kAlpha = 0.1;
    if (sample.loopMs <= 0) sample.loopMs = sample.renderMs;  // the first frame has no interval
    loopMs_ = samples_.empty() ? sample.loopMs : loopMs_ + kAlpha * (sample.loopMs - loopMs_);
    renderMs_ =
        samples_.empty() ? sample.renderMs : renderMs_ + kAlpha * (sample.renderMs - renderMs_);
    samples_.push_back(std::move(sample));
    while (samples_.size() > 1 && samples_.back().time - samples_.front().time > kSeconds)
        samples_.pop_front();
}

namespace {

// A combo over the values 0 .. count−1 (scene cameras), named by `name`.
template <class E, class Name>
bool enumCombo(const char* label, E& value, int count, Name name) {
    bool changed = false;
    if (ImGui::BeginCombo(label, name(value))) {
        for (int i = 0; i < count; ++i) {
            const E e = E(i);
            const bool selected = e == value;
            if (ImGui::Selectable(name(e), selected)) value = e, changed = true;
            if (selected) ImGui::SetItemDefaultFocus();
        }
        ImGui::EndCombo();
    }
    return changed;
}

// A combo over every named value of E (core/enum_names.h).
template <NamedEnum E>
bool enumCombo(const char* label, E& value) {
    bool changed = false;
    if (ImGui::BeginCombo(label, toString(value))) {
        for (const EnumName<E>& n : namesOf<E>()) {
            const bool selected = n.value == value;
            if (ImGui::Selectable(n.name, selected)) value = n.value, changed = true;
            if (selected) ImGui::SetItemDefaultFocus();
        }
        ImGui::EndCombo();
    }
    return changed;
}

// One setting's control, drawn from its schema entry (scene/settings_schema.h).
template <class T>
void settingControl(const SettingSpec& spec, T& value) {
    std::string label(spec.name());
    std::replace(label.begin(), label.end(), '_', ' ');
    const double lo = spec.uiHi > spec.uiLo ? spec.uiLo : spec.range.lo;
    const double hi = spec.uiHi > spec.uiLo ? spec.uiHi : spec.range.hi;
    if constexpr (std::is_same_v<T, bool>) {
        ImGui::Checkbox(label.c_str(), &value);
    } else if constexpr (std::is_same_v<T, int>) {
        if (spec.scale == UiScale::PowerOfTwo) {
            int e = int(std::lround(std::log2(std::max(double(value), 1.0))));
            char shown[32];
            std::snprintf(shown, sizeof shown, "%d", 1 << e);
            if (ImGui::SliderInt(label.c_str(), &e, int(std::log2(lo)), int(std::log2(hi)), shown))
                value = 1 << e;
        } else {
            int v = value;
            if (ImGui::SliderInt(label.c_str(), &v, int(lo), int(hi)))
                value = spec.scale == UiScale::Odd ? v | 1 : v;
        }
    } else if constexpr (std::is_same_v<T, float>) {
        ImGui::SliderFloat(label.c_str(), &value, float(lo), float(hi), "%.2f");
    } else if constexpr (NamedEnum<T>) {
        enumCombo(label.c_str(), value);
    }
    // Optional fog overrides and colours have no plain control: the fog panel edits the
    // scene's fog itself.
}

// The plain controls of the settings in one panel section: the shadow settings ("shadows",
// "shadow_options.*") or the others, those whose entry has ui and that apply now.
void settingControls(RenderSettings& r, bool shadowSettings) {
    visitSettings(r, [&](const SettingSpec& spec, auto& value) {
        const bool shadow = std::string_view(spec.key).starts_with("shadow");
        if (!spec.ui || shadow != shadowSettings || (spec.applies && !spec.applies(r))) return;
        settingControl(spec, value);
    });
}

bool colorEdit(const char* label, Color3f& c) {
    float v[3] = {c.x, c.y, c.z};
    if (!ImGui::ColorEdit3(label, v, ImGuiColorEditFlags_Float | ImGuiColorEditFlags_HDR))
        return false;
    c = {std::max(v[0], 0.0f), std::max(v[1], 0.0f), std::max(v[2], 0.0f)};
    return true;
}

bool vecEdit(const char* label, Vec3f& p, float speed) {
    float v[3] = {p.x, p.y, p.z};
    if (!ImGui::DragFloat3(label, v, speed, 0, 0, "%.3f")) return false;
    p = {v[0], v[1], v[2]};
    return true;
}

bool directionEdit(const char* label, Vec3f& d) {
    Vec3f v = d;
    if (!vecEdit(label, v, 0.01f)) return false;
    if (dot(v, v) > 1e-8f) d = normalize(v);
    return true;
}

void renderSection(ViewerState& s, UiState& ui) {
    RenderSettings& r = s.settings;
    settingControls(r, false);
    // Render size: fixed presets or the window's size times a scale.
    ImGui::Checkbox("size follows window", &ui.followWindow);
    if (ui.followWindow) {
        ImGui::SliderFloat("scale", &ui.renderScale, 0.25f, 1.0f, "%.2f");
    } else {
        static constexpr std::array<std::pair<int, int>, 6> kSizes = {
            {{320, 180}, {640, 360}, {960, 540}, {1280, 720}, {1600, 900}, {1920, 1080}}};
        char current[32];
        std::snprintf(current, sizeof current, "%dx%d", r.width, r.height);
        if (ImGui::BeginCombo("size", current)) {
            for (auto [w, h] : kSizes) {
                char name[32];
                std::snprintf(name, sizeof name, "%dx%d", w, h);
                if (ImGui::Selectable(name, w == r.width && h == r.height))
                    r.width = w, r.height = h;
            }
            ImGui::EndCombo();
        }
    }
}

void shadowSection(ViewerState& s) {
    RenderSettings& r = s.settings;
    ShadowOptions& o = r.shadowOptions;
    settingControls(r, true);
    if (r.shadows == ShadowTechnique::Izb) {
        ImGui::SliderInt("IZB grid (0: matched)", &o.izbGrid, 0, 4096);
        if (o.izbGrid > 0 && o.izbGrid < 16) o.izbGrid = 16;
    }
    ImGui::SliderInt("debug light (-1: first)", &o.debugLight, -1, std::max(0, s.lightCount() - 1));
}

void fogSection(ViewerState& s) {
    Fog& f = s.fog();
    enumCombo("fog mode", f.mode);
    if (f.mode == Fog::Mode::None) return;
    enumCombo("distance", f.distance);
    colorEdit("fog colour", f.color);
    if (f.mode == Fog::Mode::Linear) {
        ImGui::DragFloat("start", &f.start, 0.1f, 0.0f, 1e6f);
        ImGui::DragFloat("end", &f.end, 0.1f, 0.0f, 1e6f);
        if (f.end <= f.start) f.end = f.start + 1e-3f;
    } else {
        ImGui::DragFloat("density", &f.density, 0.001f, 0.0f, 10.0f, "%.4f");
    }
}

void lightsSection(ViewerState& s, UiState& ui) {
    GeneratedLights& g = s.generated;
    ImGui::Checkbox("generated lights", &g.enabled);
    if (g.enabled) {
        ImGui::Checkbox("replace the scene's lights", &g.replaceSceneLights);
        ImGui::SliderInt("count", &g.count, 1, 16384, "%d", ImGuiSliderFlags_Logarithmic);
        if (ImGui::Button("small range 1-2")) g.rangeMin = 1, g.rangeMax = 2;
        ImGui::SameLine();
        if (ImGui::Button("large range 35-40")) g.rangeMin = 35, g.rangeMax = 40;
        ImGui::DragFloatRange2("range", &g.rangeMin, &g.rangeMax, 0.05f, 0.05f, 1000.0f);
        g.rangeMin = std::max(g.rangeMin, 0.05f);
        g.rangeMax = std::max(g.rangeMax, g.rangeMin);
        ImGui::SliderFloat("intensity", &g.intensity, 0.0f, 4.0f);
        int seed = int(g.seed);
        if (ImGui::InputInt("seed", &seed)) g.seed = uint64_t(std::max(seed, 0));
    }
    LightAnimation& a = s.animation;
    ImGui::Checkbox("animate (orbit)", &a.enabled);
    if (a.enabled) {
        ImGui::SliderFloat("angular speed", &a.speed, 0.0f, 3.0f, "%.2f rad/s");
        int seed = int(a.seed);
        if (ImGui::InputInt("animation seed", &seed)) a.seed = uint64_t(std::max(seed, 0));
        ImGui::Text("time %.2f s", s.time);
        ImGui::SameLine();
        if (ImGui::Button("reset time")) s.time = 0;
    }
    colorEdit("scene ambient", s.ambient());

    const int n = s.lightCount();
    ImGui::Separator();
    ImGui::Text("%d lights", n);
    if (n == 0) return;
    ui.selectedLight = std::clamp(ui.selectedLight, 0, n - 1);
    ImGui::SliderInt("edit light", &ui.selectedLight, 0, n - 1);
    Light& l = s.light(ui.selectedLight);
    static constexpr const char* kKinds[] = {"directional", "point", "spot", "area"};
    ImGui::Text("%s (%s)", l.name.empty() ? "unnamed" : l.name.c_str(), kKinds[l.shape.index()]);
    Color3f c = l.diffuse;
    if (colorEdit("colour", c)) l.setColor(c);
    ImGui::DragFloat("light intensity", &l.intensity, 0.01f, 0.0f, 1e4f);
    bool finite = l.attenuation.finiteRange();
    if (ImGui::Checkbox("finite range", &finite))
        l.attenuation.range = finite ? 10.0f : std::numeric_limits<float>::infinity();
    if (finite) ImGui::DragFloat("light range", &l.attenuation.range, 0.05f, 0.01f, 1e5f);
    ImGui::Checkbox("casts shadows", &l.castsShadows);
    const float step = 0.002f * std::max(1.0f, length(s.bounds().extent()));
    std::visit(
        [&](auto& shape) {
            using S = std::decay_t<decltype(shape)>;
            if constexpr (std::is_same_v<S, DirectionalLight>) {
                directionEdit("direction", shape.direction);
            } else {
                vecEdit("position", shape.position, step);
                if constexpr (std::is_same_v<S, SpotLight>)
                    directionEdit("direction", shape.direction);
            }
        },
        l.shape);
}

void cameraSection(ViewerState& s, UiState& ui) {
    CameraControl& c = s.camera;
    int mode = c.mode == CameraControl::Mode::Fly ? 0 : 1;
    ImGui::RadioButton("fly", &mode, 0);
    ImGui::SameLine();
    ImGui::RadioButton("orbit", &mode, 1);
    c.mode = mode == 0 ? CameraControl::Mode::Fly : CameraControl::Mode::Orbit;
    ImGui::SameLine();
    if (ImGui::Button("frame scene (F)")) ui.requestFrameScene = true;
    ui.sceneCamera = std::clamp(ui.sceneCamera, 0, s.sceneCameraCount() - 1);
    if (enumCombo("scene camera", ui.sceneCamera, s.sceneCameraCount(),
                  [&](int i) { return s.sceneCamera(i).name.c_str(); }))
        ui.requestCamera = true;
    ImGui::SliderFloat("fly speed", &c.speed, 1e-3f, 100.0f, "%.3f u/s",
                       ImGuiSliderFlags_Logarithmic);
    const Camera cam = c.camera();
    ImGui::Text("eye    %.2f %.2f %.2f", cam.eye.x, cam.eye.y, cam.eye.z);
    ImGui::Text("target %.2f %.2f %.2f", cam.target.x, cam.target.y, cam.target.z);
    ImGui::TextDisabled("fly: WASD, E/Space up, Q down, right-drag look, wheel speed");
    ImGui::TextDisabled("orbit: left-drag, wheel dolly; Shift slower, Ctrl faster");
}

// A stable colour per pass name, in order of first appearance.
ImU32 passColor(const std::string& name) {
    static std::map<std::string, int> order;
    static constexpr ImU32 kPalette[] = {IM_COL32(86, 180, 233, 255), IM_COL32(230, 159, 0, 255),
                                         IM_COL32(0, 158, 115, 255),  IM_COL32(240, 228, 66, 255),
                                         IM_COL32(213, 94, 0, 255),   IM_COL32(204, 121, 167, 255),
                                         IM_COL32(0, 114, 178, 255),  IM_COL32(170, 170, 170, 255)};
    auto [it, added] = order.try_emplace(name, int(order.size()));
    (void)added;
    return kPalette[size_t(it->second) % std::size(kPalette)];
}

}  // namespace

float uiFontPixels(int height) {
    return std::clamp(std::round(float(height) / 36.0f), 13.0f, 32.0f);
}

float controlsWidth(int width, float fontPx) {
    return std::clamp(17.0f * fontPx, 0.2f * float(width), 0.26f * float(width));
}

void drawControls(ViewerState& s, UiState& ui) {
    const ImGuiViewport* vp = ImGui::GetMainViewport();
    const float margin = std::round(0.6f * ImGui::GetFontSize());
    const float width = controlsWidth(int(vp->WorkSize.x), ImGui::GetFontSize());
    ImGui::SetNextWindowPos(ImVec2(vp->WorkPos.x + vp->WorkSize.x - margin, vp->WorkPos.y + margin),
                            ImGuiCond_Always, ImVec2(1, 0));
    // Width fixed, height fitted to the open sections (0), at most the window's.
    ImGui::SetNextWindowSizeConstraints(ImVec2(width, 0),
                                        ImVec2(width, std::max(vp->WorkSize.y - 2 * margin, 1.0f)));
    ImGui::SetNextWindowSize(ImVec2(width, 0), ImGuiCond_Always);
    ImGui::SetNextWindowBgAlpha(0.85f);
    const bool open = ImGui::Begin("Lucerna controls", nullptr, ImGuiWindowFlags_NoResize);
    const ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
    ui.controlsRect = {pos.x, pos.y, size.x, size.y};
    if (!open) {
        ImGui::End();
        return;
    }
    // Controls take a little over half the width, their labels the rest.
    ImGui::PushItemWidth(std::round(ImGui::GetContentRegionAvail().x * 0.55f));
    if (ImGui::CollapsingHeader("render", ImGuiTreeNodeFlags_DefaultOpen)) renderSection(s, ui);
    if (ImGui::CollapsingHeader("shadows")) shadowSection(s);
    if (ImGui::CollapsingHeader("lights")) lightsSection(s, ui);
    if (ImGui::CollapsingHeader("fog")) fogSection(s);
    if (ImGui::CollapsingHeader("camera")) cameraSection(s, ui);
    ImGui::PopItemWidth();
    ImGui::Separator();
    if (ImGui::Button("screenshot (F12)")) ui.requestScreenshot = true;
    if (!ui.lastSaved.empty()) ImGui::TextWrapped("%s", ui.lastSaved.c_str());
    if (!ui.error.empty()) {
        ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 110, 90, 255));
        ImGui::TextWrapped("%s", ui.error.c_str());
        ImGui::PopStyleColor();
    }
    ImGui::TextDisabled("Tab hides the panels, Esc quits");
    ImGui::End();
}

void drawStats(const ViewerState& s, const OverlayInfo& info) {
    const ImGuiViewport* vp = ImGui::GetMainViewport();
    const float em = ImGui::GetFontSize();
    const float margin = std::round(0.6f * em);
    ImGui::SetNextWindowPos(ImVec2(vp->WorkPos.x + margin, vp->WorkPos.y + margin),
                            ImGuiCond_Always);
    ImGui::SetNextWindowBgAlpha(0.6f);
    const ImGuiWindowFlags flags =
        ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
        ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing |
        ImGuiWindowFlags_NoNav | ImGuiWindowFlags_NoMove;
    const bool open = ImGui::Begin("stats", nullptr, flags);
    if (info.rect) {
        const ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
        *info.rect = {pos.x, pos.y, size.x, size.y};
    }
    if (!open) {
        ImGui::End();
        return;
    }
    const FrameHistory& h = *info.history;
    const double loopMs = h.smoothedLoopMs();
    ImGui::Text("%.1f fps  frame %.1f ms  render %.1f ms", loopMs > 0 ? 1000.0 / loopMs : 0.0,
                loopMs, h.smoothedRenderMs());

    // The passes of each frame of the last seconds, stacked, newest on the right; lines at 30
    // and 60 frames per second.
    const float width = std::round(20 * em), height = std::round(3.5f * em);
    const ImVec2 p0 = ImGui::GetCursorScreenPos();
    ImDrawList* dl = ImGui::GetWindowDrawList();
    dl->AddRectFilled(p0, ImVec2(p0.x + width, p0.y + height), IM_COL32(0, 0, 0, 120));
    double top = 1000.0 / 30.0;
    for (const FrameSample& f : h.samples()) top = std::max(top, f.renderMs);
    top = std::ceil(top / 10.0) * 10.0;
    const auto yOf = [&](double ms) { return p0.y + height - float(ms / top) * height; };
    const size_t n = h.samples().size();
    const float barW = n ? std::max(1.0f, width / float(std::max<size_t>(n, 60))) : 1.0f;
    float x = p0.x + width - barW * float(n);
    for (const FrameSample& f : h.samples()) {
        double acc = 0;
        for (const auto& [name, ms] : f.passes) {
            dl->AddRectFilled(ImVec2(x, yOf(acc + ms)), ImVec2(x + barW, yOf(acc)),
                              passColor(name));
            acc += ms;
        }
        x += barW;
    }
    for (double fps : {30.0, 60.0}) {
        const float y = yOf(1000.0 / fps);
        dl->AddLine(ImVec2(p0.x, y), ImVec2(p0.x + width, y), IM_COL32(255, 255, 255, 90));
    }
    ImGui::Dummy(ImVec2(width, height));
    ImGui::TextDisabled("passes, %.0f s (top %.0f ms; 30, 60 fps)", FrameHistory::kSeconds, top);
    if (info.stats) {
        const FrameStats& st = *info.stats;
        int column = 0;
        for (const auto& [name, ms] : st.passes) {
            if (column++ % 2) ImGui::SameLine(std::round(12.5f * em));
            ImGui::ColorButton(name.c_str(), ImGui::ColorConvertU32ToFloat4(passColor(name)),
                               ImGuiColorEditFlags_NoTooltip,
                               ImVec2(std::round(0.7f * em), std::round(0.7f * em)));
            ImGui::SameLine();
            ImGui::Text("%s %.1f ms", name.c_str(), ms);
        }
        ImGui::Separator();
        const RenderSettings& rs = s.settings;
        const DebugViewInfo& view = debugViewInfo(rs.view);
        // The shadow-map and izb-samples views resample the light's data: no camera pass.
        if (rs.method != RenderMethod::Raster) {
            const double traceMs = passMs(st, "trace");
            const double rays = double(st.primaryRays + st.secondaryRays + st.shadowRays);
            ImGui::Text("method %s: %lld of %d samples per pixel", toString(rs.method),
                        static_cast<long long>(st.samplesPerPixel), rs.trace.samples(rs.method));
            if (traceMs > 0) {
                ImGui::Text("rays %.1f M/s", rays / traceMs * 1e-3);
                if (st.pathVertices > 0)
                    ImGui::Text("path vertices %.1f M/s", double(st.pathVertices) / traceMs * 1e-3);
            }
        } else if (rs.view != DebugView::ShadowMap && rs.view != DebugView::IzbSamples) {
            ImGui::Text("triangles %zu in, %zu drawn", st.trianglesIn, st.trianglesRasterized);
            ImGui::Text("fragments %zu", st.fragments);
        } else {
            ImGui::TextDisabled("no camera pass: the light's data");
            ImGui::TextDisabled("resampled to the image");
        }
        ImGui::Text("lights %zu", s.scene().lights.size());
        if (!st.lightListCell.empty()) {
            ImGui::SameLine();
            ImGui::Text("  per %s: mean %.1f, max %u", st.lightListCell.c_str(),
                        st.lightsPerCellMean, st.lightsPerCellMax);
        }
        ImGui::Text("%dx%d in %dx%d, %d threads, %s", s.settings.width, s.settings.height,
                    info.windowWidth, info.windowHeight, st.threads, simd::targetName());
        // What made this image: the pipeline and shading frequency for the views a pipeline
        // renders, one raster pass for the geometric and shadow views; the shadow technique
        // the frame built (shadows::techniqueFor: none for the unlit views).
        const ShadowTechnique built = shadows::techniqueFor(rs);
        const char* shadowName = built == ShadowTechnique::None ? "off" : toString(built);
        if (rs.method != RenderMethod::Raster) {
            ImGui::Text("shading %s, shadows: rays", toString(rs.shading));
        } else if (view.pipeline) {
            ImGui::Text("view %s, pipeline %s", view.name, toString(rs.pipeline));
            ImGui::Text("shading %s, shadows: %s", toString(rs.shading), shadowName);
        } else {
            ImGui::Text("view %s (its own pass)", view.name);
            ImGui::Text("shadows: %s", shadowName);
        }
    }
    ImGui::End();
}

}  // namespace lucerna::viewer
