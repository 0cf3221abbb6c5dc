// Saved views as JSON (src/io/settings_json.h): every field survives a round trip bit for bit,
// a render from a saved view equals the render it was saved from, short hand-written files
// keep the defaults, each kind of bad input fails naming the file and the field, and saving
// replaces a file atomically.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "core/error.h"
#include "io/scene_loader.h"
#include "io/settings_json.h"
#include "render/renderer.h"
#include "support/golden.h"
#include "support/test_util.h"

namespace lucerna {
namespace {

namespace fs = std::filesystem;
using test::errorOf;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr float kInfinity = std::numeric_limits<float>::infinity();

// Bitwise float equality: 0.0 ≠ −0.0, and the test says which field differs.
void expectSame(float actual, float expected, const std::string& what) {
    EXPECT_EQ(std::bit_cast<uint32_t>(actual), std::bit_cast<uint32_t>(expected))
        << what << ": " << actual << " vs " << expected;
}
void expectSame(Vec3f actual, Vec3f expected, const std::string& what) {
    expectSame(actual.x, expected.x, what + ".x");
    expectSame(actual.y, expected.y, what + ".y");
    expectSame(actual.z, expected.z, what + ".z");
}

void expectSameSettings(const RenderSettings& a, const RenderSettings& b) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.threads, b.threads);
    EXPECT_EQ(a.view, b.view);
    EXPECT_EQ(a.shading, b.shading);
    EXPECT_EQ(a.specular, b.specular);
    EXPECT_EQ(a.toneMap, b.toneMap);
    EXPECT_EQ(a.textureFilter, b.textureFilter);
    EXPECT_EQ(a.flatPoint, b.flatPoint);
    EXPECT_EQ(a.clampVertexColors, b.clampVertexColors);
    EXPECT_EQ(a.vertexFog, b.vertexFog);
    expectSame(a.exposure, b.exposure, "exposure");
    EXPECT_EQ(a.fog, b.fog);
    EXPECT_EQ(a.encoding, b.encoding);
    EXPECT_EQ(a.camera, b.camera);
    EXPECT_EQ(a.shadows, b.shadows);
    EXPECT_EQ(a.pipeline, b.pipeline);
    EXPECT_EQ(a.rasterizeTwice, b.rasterizeTwice);
    EXPECT_EQ(a.forward.cullLightsPerObject, b.forward.cullLightsPerObject);
    EXPECT_EQ(a.forward.sortFrontToBack, b.forward.sortFrontToBack);
    EXPECT_EQ(a.forward.depthPrepass, b.forward.depthPrepass);
    const ShadowOptions &x = a.shadowOptions, &y = b.shadowOptions;
    EXPECT_EQ(x.mapSize, y.mapSize);
    EXPECT_EQ(x.pcf, y.pcf);
    expectSame(x.constantBias, y.constantBias, "constantBias");
    expectSame(x.slopeBias, y.slopeBias, "slopeBias");
    expectSame(x.normalBias, y.normalBias, "normalBias");
    EXPECT_EQ(x.softShadows, y.softShadows);
    EXPECT_EQ(x.multiMapSize, y.multiMapSize);
    EXPECT_EQ(x.fitToView, y.fitToView);
    EXPECT_EQ(x.areaSamples, y.areaSamples);
    EXPECT_EQ(x.maxLights, y.maxLights);
    EXPECT_EQ(x.debugLight, y.debugLight);
    EXPECT_EQ(x.izbGrid, y.izbGrid);
}

void expectSameCamera(const Camera& a, const Camera& b) {
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.projection, b.projection);
    expectSame(a.eye, b.eye, "eye");
    expectSame(a.target, b.target, "target");
    expectSame(a.up, b.up, "up");
    expectSame(a.fovYDeg, b.fovYDeg, "fovYDeg");
    expectSame(a.orthoHeight, b.orthoHeight, "orthoHeight");
    expectSame(a.zNear, b.zNear, "zNear");
    expectSame(a.zFar, b.zFar, "zFar");
}

void expectSameLight(const Light& a, const Light& b) {
    const std::string n = "light '" + b.name + "' ";
    EXPECT_EQ(a.name, b.name);
    ASSERT_EQ(a.shape.index(), b.shape.index()) << n;
    if (const auto* d = std::get_if<DirectionalLight>(&b.shape)) {
        expectSame(std::get<DirectionalLight>(a.shape).direction, d->direction, n + "direction");
    } else if (const auto* p = std::get_if<PointLight>(&b.shape)) {
        expectSame(std::get<PointLight>(a.shape).position, p->position, n + "position");
    } else if (const auto* s = std::get_if<SpotLight>(&b.shape)) {
        const auto& t = std::get<SpotLight>(a.shape);
        expectSame(t.position, s->position, n + "position");
        expectSame(t.direction, s->direction, n + "direction");
        EXPECT_EQ(t.cone, s->cone) << n;
        expectSame(t.cutoffDeg, s->cutoffDeg, n + "cutoffDeg");
        expectSame(t.exponent, s->exponent, n + "exponent");
        expectSame(t.innerDeg, s->innerDeg, n + "innerDeg");
        expectSame(t.outerDeg, s->outerDeg, n + "outerDeg");
    } else if (const auto* r = std::get_if<AreaLight>(&b.shape)) {
        const auto& t = std::get<AreaLight>(a.shape);
        EXPECT_EQ(t.shape, r->shape) << n;
        expectSame(t.position, r->position, n + "position");
        expectSame(t.normal, r->normal, n + "normal");
        expectSame(t.uAxis, r->uAxis, n + "uAxis");
        expectSame(t.halfWidth, r->halfWidth, n + "halfWidth");
        expectSame(t.halfHeight, r->halfHeight, n + "halfHeight");
        expectSame(t.radius, r->radius, n + "radius");
        EXPECT_EQ(t.samples, r->samples) << n;
        EXPECT_EQ(t.twoSided, r->twoSided) << n;
    }
    expectSame(a.ambient, b.ambient, n + "ambient");
    expectSame(a.diffuse, b.diffuse, n + "diffuse");
    expectSame(a.specular, b.specular, n + "specular");
    expectSame(a.intensity, b.intensity, n + "intensity");
    EXPECT_EQ(a.attenuation.model, b.attenuation.model) << n;
    expectSame(a.attenuation.constant, b.attenuation.constant, n + "constant");
    expectSame(a.attenuation.linear, b.attenuation.linear, n + "linear");
    expectSame(a.attenuation.quadratic, b.attenuation.quadratic, n + "quadratic");
    expectSame(a.attenuation.range, b.attenuation.range, n + "range");
    EXPECT_EQ(a.castsShadows, b.castsShadows) << n;
}

void expectSameFog(const Fog& a, const Fog& b) {
    EXPECT_EQ(a.mode, b.mode);
    EXPECT_EQ(a.distance, b.distance);
    expectSame(a.color, b.color, "fog color");
    expectSame(a.start, b.start, "fog start");
    expectSame(a.end, b.end, "fog end");
    expectSame(a.density, b.density, "fog density");
}

void expectSameView(const SavedView& a, const SavedView& b) {
    EXPECT_EQ(a.scene, b.scene);
    expectSameSettings(a.settings, b.settings);
    ASSERT_EQ(a.camera.has_value(), b.camera.has_value());
    if (b.camera) expectSameCamera(*a.camera, *b.camera);
    ASSERT_EQ(a.lights.has_value(), b.lights.has_value());
    if (b.lights) {
        ASSERT_EQ(a.lights->size(), b.lights->size());
        for (size_t i = 0; i < b.lights->size(); ++i)
            expectSameLight((*a.lights)[i], (*b.lights)[i]);
    }
    ASSERT_EQ(a.fog.has_value(), b.fog.has_value());
    if (b.fog) expectSameFog(*a.fog, *b.fog);
    ASSERT_EQ(a.ambient.has_value(), b.ambient.has_value());
    if (b.ambient) expectSame(*a.ambient, *b.ambient, "ambient");
}

// Every field away from its default; floats that need all 17 digits of their double.
SavedView everyFieldSet() {
    SavedView v;
    v.scene = "scenes/atrium.toml";
    RenderSettings& s = v.settings;
    s.width = 333;
    s.height = 217;
    s.threads = 3;
    s.view = DebugView::Specular;
    s.shading = ShadingMode::Flat;
    s.specular = SpecularModel::Phong;
    s.toneMap = ToneMap::Aces;
    s.textureFilter = TextureFilter::Bilinear;
    s.flatPoint = FlatPoint::LastVertex;
    s.clampVertexColors = true;
    s.vertexFog = false;
    s.exposure = -1.3f;
    s.fog.distance = Fog::Distance::Radial;
    s.fog.mode = Fog::Mode::Exponential;
    s.fog.color = Color3f{0.1f, 0.2f, 0.3f};
    s.fog.density = 0.07f;
    s.encoding = Encoding::Linear;
    s.camera = 2;
    s.shadows = ShadowTechnique::RayTraced;
    s.pipeline = PipelineKind::Forward;
    s.rasterizeTwice = true;
    s.forward = {false, true, true};
    ShadowOptions& o = s.shadowOptions;
    o.mapSize = 777;
    o.pcf = 5;
    o.constantBias = 0.1f;
    o.slopeBias = 1e-7f;
    o.normalBias = 999.99f;
    o.softShadows = SoftShadows::MultiMap;
    o.multiMapSize = 48;
    o.fitToView = false;
    o.areaSamples = 9;
    o.maxLights = 3;
    o.debugLight = 4;
    o.izbGrid = 100;

    Camera c;
    c.name = "close-up \"quoted\" ü";
    c.projection = Camera::Projection::Orthographic;
    c.eye = {0.1f, -3.4e18f, 1e-7f};  // 3.4e38 would overflow |target − eye|²
    c.target = {1.0f / 3.0f, 2.0f / 3.0f, -0.0f};
    c.up = {0.0f, 0.0f, 1.0f};
    c.fovYDeg = 33.3f;
    c.orthoHeight = 7.77f;
    c.zNear = -2.5f;  // orthographic: near may be negative
    c.zFar = 123.456f;
    v.camera = c;

    std::vector<Light> lights;
    {
        Light l;
        l.name = "sun";
        l.shape = DirectionalLight{{0.3f, -0.9f, 0.1f}};
        l.ambient = {0.01f, 0.02f, 0.03f};
        l.diffuse = {0.9f, 0.8f, 0.7f};
        l.specular = {0.6f, 0.5f, 0.4f};
        l.intensity = 2.5f;
        l.castsShadows = false;
        lights.push_back(l);
    }
    {
        Light l;
        l.name = "bulb";
        l.shape = PointLight{{1e-7f, 0.1f, 3.4e38f}};
        l.attenuation = {Attenuation::Model::Polynomial, 0.5f, 0.25f, 0.125f, 12.5f};
        l.intensity = 0.1f;
        lights.push_back(l);
    }
    {
        Light l;
        l.name = "gl spot";
        SpotLight sp;
        sp.position = {1, 2, 3};
        sp.direction = {0, -1, 0.2f};
        sp.cone = SpotLight::Cone::OpenGL;
        sp.cutoffDeg = 22.5f;
        sp.exponent = 12.0f;
        sp.innerDeg = 5.0f;
        sp.outerDeg = 40.0f;
        l.shape = sp;
        l.attenuation.model = Attenuation::Model::InverseSquare;  // infinite range
        lights.push_back(l);
    }
    {
        Light l;
        l.name = "soft spot";
        SpotLight sp;
        sp.position = {-1, 2, -3};
        sp.direction = {0.1f, -1, 0};
        sp.cone = SpotLight::Cone::Smooth;
        sp.innerDeg = 10.1f;
        sp.outerDeg = 35.7f;
        l.shape = sp;
        l.attenuation.model = Attenuation::Model::InverseSquare;
        l.attenuation.range = 8.0f;
        lights.push_back(l);
    }
    {
        Light l;
        l.name = "panel";
        AreaLight a;
        a.shape = AreaLight::Shape::Rectangle;
        a.position = {0, 3.9f, 0};
        a.normal = {0, -1, 0};
        a.uAxis = {0, 0, 1};
        a.halfWidth = 0.7f;
        a.halfHeight = 0.3f;
        a.samples = 7;
        a.twoSided = true;
        l.shape = a;
        lights.push_back(l);
    }
    {
        Light l;
        l.name = "disk";
        AreaLight a;
        a.shape = AreaLight::Shape::Disk;
        a.position = {2, 3, 1};
        a.normal = {-0.5f, -1, 0};
        a.radius = 0.2f;
        a.samples = 32;
        l.shape = a;
        l.attenuation = {Attenuation::Model::InverseSquare, 1, 0, 0, 6.0f};
        lights.push_back(l);
    }
    v.lights = lights;
    v.fog = Fog{Fog::Mode::Linear, Fog::Distance::Radial, {0.2f, 0.3f, 0.4f}, 1.5f, 40.25f, 0.07f};
    v.ambient = Color3f{0.03f, 0.1f, 1e-7f};
    return v;
}

std::string parseError(const std::string& text) {
    return errorOf([&] { parseSavedViewJson(text, "view.json"); });
}

// A folder of its own under the test output folder, emptied.
fs::path freshFolder(const std::string& name) {
    const fs::path folder = fs::path(test::testOutputPath("settings_json")) / name;
    fs::remove_all(folder);
    fs::create_directories(folder);
    return folder;
}

std::vector<std::string> filesIn(const fs::path& folder) {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder))
        names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

std::string readText(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// ---------------------------------------------------------------------------------------------

TEST(SettingsJson, RoundTripKeepsEveryFieldBitExactly) {
    const SavedView view = everyFieldSet();
    const std::string json = savedViewToJson(view);
    const SavedView back = parseSavedViewJson(json, "view.json");
    expectSameView(back, view);
    // Writing again gives the same text: the format is stable.
    EXPECT_EQ(savedViewToJson(back), json);
}

TEST(SettingsJson, AwkwardFloatsRoundTripBitExactly) {
    const float awkward[] = {0.1f,
                             1e-7f,
                             3.4e38f,
                             -3.4e38f,
                             std::numeric_limits<float>::max(),
                             std::numeric_limits<float>::min(),
                             std::numeric_limits<float>::denorm_min(),
                             1e-40f,
                             -0.0f,
                             std::nextafter(1.0f, 2.0f),
                             std::nextafter(1.0f, 0.0f),
                             16777217.0f,
                             0.3f};
    for (float f : awkward) {
        SavedView v;
        PointLight p{{f, -f, f * 0.5f}};
        Light l;
        l.shape = p;
        v.lights = std::vector<Light>{l};
        const SavedView back = parseSavedViewJson(savedViewToJson(v), "view.json");
        ASSERT_TRUE(back.lights);
        expectSame(std::get<PointLight>((*back.lights)[0].shape).position, p.position,
                   fmt::format("position from {}", f));
    }
}

// Floats are written short (0.1f as 0.1) and still read back bit for bit: every finite float
// of 60,000 random bit patterns, through the file format.
TEST(SettingsJson, RandomFloatsRoundTripBitExactly) {
    uint64_t state = 0x9E3779B97F4A7C15ull;
    auto nextFloat = [&] {
        for (;;) {  // splitmix64, keeping finite patterns
            state += 0x9E3779B97F4A7C15ull;
            uint64_t z = state;
            z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
            z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
            const float f = std::bit_cast<float>(uint32_t(z ^ (z >> 31)));
            if (std::isfinite(f)) return f;
        }
    };
    SavedView v;
    v.lights.emplace();
    for (int i = 0; i < 20000; ++i) {
        Light l;
        l.shape = PointLight{{nextFloat(), nextFloat(), nextFloat()}};
        v.lights->push_back(l);
    }
    const SavedView back = parseSavedViewJson(savedViewToJson(v), "view.json");
    ASSERT_TRUE(back.lights);
    ASSERT_EQ(back.lights->size(), v.lights->size());
    size_t differing = 0;
    for (size_t i = 0; i < v.lights->size(); ++i) {
        const Vec3f a = std::get<PointLight>((*back.lights)[i].shape).position;
        const Vec3f b = std::get<PointLight>((*v.lights)[i].shape).position;
        for (int k = 0; k < 3; ++k)
            differing += std::bit_cast<uint32_t>(a[k]) != std::bit_cast<uint32_t>(b[k]);
    }
    EXPECT_EQ(differing, 0u);
}

TEST(SettingsJson, LayoutUsesTheCliNamesInAStableOrder) {
    SavedView v;
    v.scene = "builtin:atrium";
    v.settings.pipeline = PipelineKind::ForwardPlus;
    v.settings.shadows = ShadowTechnique::Map;
    v.settings.exposure = 0.1f;
    Light l;
    l.name = "lamp";
    v.lights = std::vector<Light>{l};
    const std::string json = savedViewToJson(v);
    // Two-space indent, the version first, the sections in the documented order.
    EXPECT_TRUE(json.starts_with("{\n  \"lucerna_view\": 2,\n  \"scene\": \"builtin:atrium\",\n"))
        << json;
    const auto at = [&](const char* key) { return json.find(key); };
    EXPECT_LT(at("\"width\""), at("\"height\""));
    EXPECT_LT(at("\"height\""), at("\"threads\""));
    EXPECT_LT(at("\"exposure\""), at("\"shadow_options\""));
    EXPECT_LT(at("\"shadow_options\""), at("\"fog\""));
    EXPECT_LT(at("\"settings\""), at("\"lights\""));
    EXPECT_THAT(json, HasSubstr("\"pipeline\": \"forward-plus\""));
    EXPECT_THAT(json, HasSubstr("\"shadows\": \"map\""));
    EXPECT_THAT(json, HasSubstr("\"texture_filter\": \"trilinear\""));
    EXPECT_THAT(json, HasSubstr("\"flat_point\": \"centroid\""));
    EXPECT_THAT(json, HasSubstr("\"encoding\": \"srgb\""));
    EXPECT_THAT(json, HasSubstr("\"fog\": {\n      \"mode\": null,\n      \"distance\": null"));
    EXPECT_THAT(json, HasSubstr("\"type\": \"point\""));
    EXPECT_THAT(json, HasSubstr("\"range\": null"));  // infinity
    // Readable numbers: the shortest decimal of each float, vectors on one line.
    EXPECT_THAT(json, HasSubstr("\"diffuse\": [1.0, 1.0, 1.0]"));
    EXPECT_THAT(json, HasSubstr("\"exposure\": 0.1,"));
    EXPECT_THAT(json, HasSubstr("\"constant_bias\": 0.5,"));
    // Sections the view does not set are not written (they keep the scene's).
    EXPECT_THAT(json, Not(HasSubstr("\n  \"camera\"")));
    EXPECT_THAT(json, Not(HasSubstr("\n  \"fog\"")));
    EXPECT_THAT(json, Not(HasSubstr("\n  \"ambient\"")));
}

TEST(SettingsJson, ShortFileKeepsTheDefaults) {
    const SavedView v = parseSavedViewJson(
        R"({"scene": "builtin:cube", "settings": {"width": 64, "shadow_options": {"pcf": 3}},
            "lights": [{"type": "spot", "cone": "opengl"}]})",
        "short.json");
    EXPECT_EQ(v.scene, "builtin:cube");
    RenderSettings expected;
    expected.width = 64;
    expected.shadowOptions.pcf = 3;
    expectSameSettings(v.settings, expected);
    EXPECT_FALSE(v.camera);
    EXPECT_FALSE(v.fog);
    EXPECT_FALSE(v.ambient);
    ASSERT_TRUE(v.lights);
    ASSERT_EQ(v.lights->size(), 1u);
    Light light;
    SpotLight spot;
    spot.cone = SpotLight::Cone::OpenGL;
    light.shape = spot;
    expectSameLight((*v.lights)[0], light);
    // An empty object is the default view.
    const SavedView empty = parseSavedViewJson("{}", "empty.json");
    EXPECT_EQ(empty.scene, "builtin:demo");
    expectSameSettings(empty.settings, RenderSettings{});
}

// The viewer's job: what it showed, saved, must render the same from a fresh scene.
TEST(SettingsJson, RenderFromASavedViewEqualsTheOriginal) {
    struct Case {
        const char* name;
        void (*configure)(RenderSettings&);
    };
    const Case cases[] = {
        {"forward gouraud, shadow maps",
         [](RenderSettings& s) {
             s.shading = ShadingMode::Gouraud;
             s.specular = SpecularModel::Phong;
             s.toneMap = ToneMap::Reinhard;
             s.exposure = 0.37f;
             s.fog.distance = Fog::Distance::Radial;
             s.shadows = ShadowTechnique::Map;
             s.shadowOptions.mapSize = 256;
             s.shadowOptions.pcf = 3;
             s.shadowOptions.constantBias = 0.7f;
         }},
        {"forward-plus phong, linear encoding",
         [](RenderSettings& s) {
             s.pipeline = PipelineKind::ForwardPlus;
             s.toneMap = ToneMap::Aces;
             s.encoding = Encoding::Linear;
             s.textureFilter = TextureFilter::Bilinear;
             s.exposure = -0.6f;
         }},
    };
    Renderer renderer(2);
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        // The viewer's state: the demo with edited lights, its own camera, fog and ambient.
        Scene scene = loadScene("builtin:demo").scene;
        ASSERT_GE(scene.lights.size(), 2u);
        scene.lights[0].setColor({0.9f, 0.7f, 0.55f});
        scene.lights[0].intensity = 1.3f;
        scene.lights.erase(scene.lights.begin() + 1);
        {
            Light spot;
            spot.name = "added spot";
            SpotLight s;
            s.position = {1.7f, 3.1f, 2.2f};
            s.direction = {-0.4f, -1.0f, -0.5f};
            s.cone = SpotLight::Cone::OpenGL;
            s.cutoffDeg = 28.0f;
            s.exponent = 6.0f;
            spot.shape = s;
            spot.setColor({0.3f, 0.6f, 1.0f});
            spot.intensity = 9.0f;
            spot.attenuation = {Attenuation::Model::InverseSquare, 1, 0, 0, 11.0f};
            scene.lights.push_back(spot);
            Light disk;
            disk.name = "added disk";
            AreaLight a;
            a.shape = AreaLight::Shape::Disk;
            a.position = {-1.5f, 2.6f, -0.7f};
            a.normal = {0.2f, -1.0f, 0.1f};
            a.radius = 0.4f;
            a.samples = 4;
            disk.shape = a;
            disk.setColor({1.0f, 0.5f, 0.3f});
            disk.intensity = 4.0f;
            disk.attenuation.model = Attenuation::Model::InverseSquare;
            scene.lights.push_back(disk);
        }
        Camera camera;
        camera.name = "viewer";
        camera.eye = {3.1f, 2.3f, 5.7f};
        camera.target = {0.1f, 0.5f, 0.0f};
        camera.fovYDeg = 51.5f;
        scene.cameras.push_back(camera);
        scene.fog =
            Fog{Fog::Mode::Linear, Fog::Distance::Plane, {0.1f, 0.1f, 0.15f}, 2.0f, 14.0f, 0.02f};
        scene.ambient = {0.05f, 0.07f, 0.1f};
        RenderSettings settings;
        settings.width = 96;
        settings.height = 64;
        settings.threads = 2;
        c.configure(settings);
        settings.camera = int(scene.cameras.size()) - 1;
        const Frame original = renderer.render(scene, settings);

        // Saved and loaded through a file, applied to a freshly loaded demo.
        SavedView view;
        view.scene = "builtin:demo";
        view.settings = settings;
        view.settings.camera = -1;  // applySavedView points it at the saved camera
        view.camera = camera;
        view.lights = scene.lights;
        view.fog = scene.fog;
        view.ambient = scene.ambient;
        const std::string path = (freshFolder("render") / "view.json").string();
        saveSavedView(path, view);
        const SavedView loaded = loadSavedView(path);
        Scene fresh = loadScene(loaded.scene).scene;
        RenderSettings freshSettings;
        applySavedView(loaded, fresh, freshSettings);
        EXPECT_EQ(freshSettings.camera, settings.camera);
        const Frame again = renderer.render(fresh, freshSettings);

        ASSERT_EQ(again.image.width(), original.image.width());
        ASSERT_EQ(again.image.height(), original.image.height());
        EXPECT_EQ(again.encoding, original.encoding);
        size_t differing = 0;
        for (int y = 0; y < original.image.height(); ++y)
            for (int x = 0; x < original.image.width(); ++x)
                for (int k = 0; k < 4; ++k)
                    if (std::bit_cast<uint32_t>(again.image.at(x, y)[k]) !=
                        std::bit_cast<uint32_t>(original.image.at(x, y)[k]))
                        ++differing;
        EXPECT_EQ(differing, 0u);
        // The scene changes matter, so the test is not vacuous: the unedited demo differs.
        Scene plain = loadScene("builtin:demo").scene;
        RenderSettings plainSettings = settings;
        plainSettings.camera = -1;
        const Frame unedited = renderer.render(plain, plainSettings);
        EXPECT_NE(std::memcmp(unedited.image.pixels().data(), original.image.pixels().data(),
                              original.image.pixels().size() * sizeof(Vec4f)),
                  0);
    }
}

TEST(SettingsJson, ApplyReplacesOnlyWhatTheViewSets) {
    Scene scene = loadScene("builtin:demo").scene;
    const Scene before = scene;
    SavedView view;
    view.settings.width = 200;
    RenderSettings settings;
    applySavedView(view, scene, settings);
    EXPECT_EQ(settings.width, 200);
    EXPECT_EQ(settings.camera, -1);
    EXPECT_EQ(scene.cameras.size(), before.cameras.size());
    ASSERT_EQ(scene.lights.size(), before.lights.size());
    for (size_t i = 0; i < scene.lights.size(); ++i)
        expectSameLight(scene.lights[i], before.lights[i]);
    expectSameFog(scene.fog, before.fog);
    expectSame(scene.ambient, before.ambient, "ambient");

    view.camera = Camera{};
    view.lights = std::vector<Light>{};
    view.fog = Fog{};
    view.ambient = Color3f{0.5f};
    applySavedView(view, scene, settings);
    ASSERT_EQ(scene.cameras.size(), before.cameras.size() + 1);
    EXPECT_EQ(settings.camera, int(before.cameras.size()));
    EXPECT_TRUE(scene.lights.empty());
    EXPECT_EQ(scene.fog.mode, Fog::Mode::None);
    expectSame(scene.ambient, Color3f{0.5f}, "ambient");

    // A camera index the scene does not have fails here, not in the renderer.
    SavedView far;
    far.settings.camera = 40;
    EXPECT_THAT(errorOf([&] { applySavedView(far, scene, settings); }),
                HasSubstr("camera 40 is out of range"));
}

TEST(SettingsJson, SyntaxErrorNamesLineAndColumn) {
    const std::string msg =
        parseError("{\n  \"scene\": \"builtin:demo\",\n  \"settings\": {\"width\": 96,,}\n}");
    EXPECT_THAT(msg, HasSubstr("view.json:3:28: invalid JSON"));
    EXPECT_THAT(parseError(""), HasSubstr("view.json:1:1: invalid JSON"));
    EXPECT_THAT(parseError("{\"a\": 1e999}"), HasSubstr("view.json"));
    EXPECT_THAT(parseError("[1, 2]"), HasSubstr("view.json: top level: expected a JSON object"));
}

TEST(SettingsJson, UnknownKeysAreNamedWithTheValidOnes) {
    std::string msg = parseError(R"({"settings": {"widht": 96}})");
    EXPECT_THAT(msg, HasSubstr("view.json: settings.widht: unknown key in settings"));
    EXPECT_THAT(msg, HasSubstr("width"));
    EXPECT_THAT(parseError(R"({"setings": {}})"),
                HasSubstr("view.json: setings: unknown key at the top level"));
    EXPECT_THAT(parseError(R"({"settings": {"shadow_options": {"pfc": 3}}})"),
                HasSubstr("settings.shadow_options.pfc: unknown key"));
    // Keys depend on the light's type: a point light has no direction.
    msg = parseError(
        R"({"lights": [{"type": "directional"}, {"type": "point", "direction": [0, -1, 0]}]})");
    EXPECT_THAT(msg, HasSubstr("lights[1].direction: unknown key for a point light"));
    EXPECT_THAT(msg, HasSubstr("position"));
    EXPECT_THAT(parseError(R"({"lights": [{"type": "spot", "attenuation": {"rnage": 3}}]})"),
                HasSubstr("lights[0].attenuation.rnage: unknown key"));
    EXPECT_THAT(parseError(R"({"fog": {"colour": [0, 0, 0]}})"),
                HasSubstr("fog.colour: unknown key in fog"));
    EXPECT_THAT(parseError(R"({"camera": {"fov": 40}})"), HasSubstr("camera.fov: unknown key"));
}

TEST(SettingsJson, BadEnumNamesListTheValidOnes) {
    EXPECT_THAT(parseError(R"({"settings": {"pipeline": "tiled"}})"),
                HasSubstr("view.json: settings.pipeline: unknown pipeline 'tiled', expected one "
                          "of: forward, deferred, forward-plus, clustered"));
    EXPECT_THAT(parseError(R"({"settings": {"flat_point": "first"}})"),
                HasSubstr("settings.flat_point: unknown flat point 'first', expected one of: "
                          "centroid, last-vertex"));
    EXPECT_THAT(parseError(R"({"settings": {"encoding": "gamma"}})"),
                HasSubstr("settings.encoding: unknown encoding 'gamma', expected one of: srgb, "
                          "linear"));
    EXPECT_THAT(parseError(R"({"settings": {"fog": {"distance": "manhattan"}}})"),
                HasSubstr("expected one of: plane, radial"));
    EXPECT_THAT(parseError(R"({"fog": {"mode": "thick"}})"),
                HasSubstr("fog.mode: unknown fog mode 'thick', expected one of: none, linear, "
                          "exp, exp2"));
    EXPECT_THAT(parseError(R"({"lights": [{"type": "laser"}]})"),
                HasSubstr("lights[0].type: unknown light type 'laser', expected one of: "
                          "directional, point, spot, area"));
    EXPECT_THAT(parseError(R"({"lights": [{"type": "spot", "cone": "hard"}]})"),
                HasSubstr("expected one of: opengl, smooth"));
    EXPECT_THAT(parseError(R"({"lights": [{"type": "area", "shape": "ring"}]})"),
                HasSubstr("expected one of: rectangle, disk"));
    EXPECT_THAT(parseError(R"({"lights": [{"type": "point", "attenuation": {"model": "cubic"}}]})"),
                HasSubstr("expected one of: none, inverse-square, polynomial"));
    EXPECT_THAT(parseError(R"({"camera": {"projection": "fisheye"}})"),
                HasSubstr("expected one of: perspective, orthographic"));
    EXPECT_THAT(parseError(R"({"lights": [{"name": "x"}]})"),
                HasSubstr("lights[0]: a light needs a \"type\""));
}

TEST(SettingsJson, WrongTypesNameTheFieldPath) {
    EXPECT_THAT(parseError(R"({"settings": {"shadow_options": {"pcf": "3"}}})"),
                HasSubstr("view.json: settings.shadow_options.pcf: expected an integer in [1, "
                          "31], got a string \"3\""));
    EXPECT_THAT(parseError(R"({"settings": {"shadow_options": {"pcf": 3.5}}})"),
                HasSubstr("settings.shadow_options.pcf: expected an integer"));
    EXPECT_THAT(parseError(R"({"settings": {"width": 1e3}})"),
                HasSubstr("settings.width: expected an integer"));
    EXPECT_THAT(parseError(R"({"settings": {"vertex_fog": 1}})"),
                HasSubstr("settings.vertex_fog: expected a boolean"));
    EXPECT_THAT(parseError(R"({"settings": {"view": 3}})"),
                HasSubstr("settings.view: expected a string naming the view, one of: shaded, "));
    EXPECT_THAT(parseError(R"({"settings": {"view": 3}})"), HasSubstr("; got an integer (3)"));
    EXPECT_THAT(parseError(R"({"settings": []})"),
                HasSubstr("settings: expected an object, got an array"));
    EXPECT_THAT(parseError(R"({"camera": {"eye": [1, 2]}})"),
                HasSubstr("camera.eye: expected an array of 3 numbers"));
    EXPECT_THAT(parseError(R"({"lights": [{"type": "point", "diffuse": [1, "1", 1]}]})"),
                HasSubstr("lights[0].diffuse[1]: expected a number >= 0, got a string"));
    EXPECT_THAT(parseError(R"({"lights": {}})"), HasSubstr("lights: expected an array"));
    EXPECT_THAT(parseError(R"({"lights": [3]})"), HasSubstr("lights[0]: expected an object"));
    EXPECT_THAT(parseError(R"({"ambient": 0.5})"), HasSubstr("ambient: expected an array of 3"));
    EXPECT_THAT(parseError(R"({"scene": 7})"), HasSubstr("scene: expected a string"));
    EXPECT_THAT(parseError(R"({"lucerna_view": 1})"),
                HasSubstr("lucerna_view: expected format version 2"));
}

TEST(SettingsJson, OutOfRangeValuesFailWithThePath) {
    // pcf = 2 passes the type and 1..31 checks; RenderSettings::validate refuses it.
    EXPECT_THAT(parseError(R"({"settings": {"shadow_options": {"pcf": 2}}})"),
                HasSubstr("view.json: settings: shadow_options.pcf (--pcf): the PCF kernel side "
                          "must be odd"));
    EXPECT_THAT(parseError(R"({"settings": {"shadow_options": {"pcf": 33}}})"),
                HasSubstr("settings.shadow_options.pcf: expected an integer in [1, 31], got 33"));
    EXPECT_THAT(parseError(R"({"settings": {"width": 0}})"),
                HasSubstr("settings.width: expected an integer in [1, 16384], got 0"));
    EXPECT_THAT(parseError(R"({"settings": {"width": 99999999999999999999}})"),
                HasSubstr("settings.width: expected an integer"));
    EXPECT_THAT(parseError(R"({"settings": {"exposure": 100}})"),
                HasSubstr("settings.exposure: expected a number in [-64, 64], got 100"));
    EXPECT_THAT(parseError(R"({"settings": {"pipeline": "deferred", "shading": "flat"}})"),
                HasSubstr("view.json: settings: pipeline deferred shades per pixel"));
    EXPECT_THAT(parseError(R"({"camera": {"eye": [0, 0, 0], "target": [0, 0, 0]}})"),
                HasSubstr("view.json: camera: camera 'camera' has eye == target"));
    EXPECT_THAT(parseError(R"({"camera": {"fov_y_deg": 190}})"),
                HasSubstr("view.json: camera: camera 'camera' fov must be in (0, 180)"));
    EXPECT_THAT(parseError(R"({"lights": [{"type": "point", "intensity": -1}]})"),
                HasSubstr("lights[0].intensity: expected a number >= 0, got -1"));
    EXPECT_THAT(parseError(R"({"lights": [{"type": "point", "attenuation": {"range": 0}}]})"),
                HasSubstr("lights[0].attenuation.range: expected a number > 0"));
    EXPECT_THAT(parseError(R"({"lights": [{"type": "area", "samples": 0}]})"),
                HasSubstr("lights[0].samples: expected an integer in [1, 4096], got 0"));
    EXPECT_THAT(parseError(R"({"lights": [{"type": "directional", "direction": [0, 0, 0]}]})"),
                HasSubstr("lights[0].direction: expected a non-zero direction"));
    EXPECT_THAT(parseError(R"({"fog": {"density": -0.1}})"),
                HasSubstr("fog.density: expected a number >= 0"));
    EXPECT_THAT(parseError(R"({"lights": [{"type": "point", "position": [1e39, 0, 0]}]})"),
                HasSubstr("lights[0].position[0]: expected a finite number that fits a 32-bit"));
    // FLT_MAX's shortest decimal reads back (above); the midpoint to 2^128 rounds to infinity.
    EXPECT_THAT(parseError(R"({"ambient": [3.4028235677973366e38, 0, 0]})"),
                HasSubstr("ambient[0]: expected a number >= 0 that fits a 32-bit float"));
}

TEST(SettingsJson, NaNAndInfinityAreRefused) {
    // On write, naming the field; +infinity only where it means "no range" (null).
    SavedView v;
    Light l;
    l.intensity = std::numeric_limits<float>::quiet_NaN();
    v.lights = std::vector<Light>{l};
    EXPECT_THAT(errorOf([&] { savedViewToJson(v); }), HasSubstr("lights[0].intensity"));
    v.lights = std::nullopt;
    v.ambient = Color3f{0, kInfinity, 0};
    EXPECT_THAT(errorOf([&] { savedViewToJson(v); }), HasSubstr("ambient[1]"));
    v.ambient = std::nullopt;
    l.intensity = 1;
    l.attenuation.range = -kInfinity;
    v.lights = std::vector<Light>{l};
    EXPECT_THAT(errorOf([&] { savedViewToJson(v); }), HasSubstr("lights[0].attenuation.range"));
    // On read: JSON has no NaN literal; null stands for infinity only in a range.
    EXPECT_THAT(parseError(R"({"settings": {"exposure": NaN}})"), HasSubstr("invalid JSON"));
    EXPECT_THAT(parseError(R"({"settings": {"exposure": null}})"),
                HasSubstr("settings.exposure: expected a number in [-64, 64], got null"));
    EXPECT_THAT(parseError(R"({"fog": {"start": null}})"), HasSubstr("fog.start: expected"));
    const SavedView r = parseSavedViewJson(
        R"({"lights": [{"type": "point", "attenuation": {"range": null}}]})", "view.json");
    EXPECT_EQ((*r.lights)[0].attenuation.range, kInfinity);
}

TEST(SettingsJson, UnreadableFileNamesThePath) {
    const fs::path folder = freshFolder("unreadable");
    const std::string missing = (folder / "missing.json").string();
    EXPECT_THAT(errorOf([&] { loadSavedView(missing); }), HasSubstr(missing));
    EXPECT_THAT(errorOf([&] { loadSavedView(folder.string()); }), HasSubstr(folder.string()));
    const std::string bad = test::writeTestFile("settings_json/unreadable/bad.json", "{\"x\"");
    EXPECT_THAT(errorOf([&] { loadSavedView(bad); }), HasSubstr(bad + ":1:"));
}

TEST(SettingsJson, SaveIntoAMissingFolderThrowsAndLeavesNothing) {
    const fs::path folder = freshFolder("missing_folder");
    const fs::path path = folder / "no" / "such" / "view.json";
    const std::string msg = errorOf([&] { saveSavedView(path.string(), everyFieldSet()); });
    EXPECT_THAT(msg, HasSubstr(path.string()));
    EXPECT_FALSE(fs::exists(folder / "no"));
    EXPECT_TRUE(filesIn(folder).empty());
}

TEST(SettingsJson, SaveReplacesAGoodFileWithACompleteOne) {
    const fs::path folder = freshFolder("replace");
    const std::string path = (folder / "view.json").string();
    SavedView first;
    first.settings.width = 100;
    saveSavedView(path, first);
    SavedView second = everyFieldSet();
    second.scene = "builtin:atrium";  // a scene file is rewritten relative to the view's folder
    saveSavedView(path, second);
    // The new view, whole, and no temporary file left beside it.
    expectSameView(loadSavedView(path), second);
    EXPECT_EQ(readText(path), savedViewToJson(second) + "\n");
    EXPECT_EQ(filesIn(folder), std::vector<std::string>{"view.json"});
    // A target that cannot be replaced (a folder) fails and leaves no temporary file.
    fs::create_directory(folder / "taken");
    EXPECT_THAT(errorOf([&] { saveSavedView((folder / "taken").string(), second); }),
                HasSubstr("taken"));
    EXPECT_EQ(filesIn(folder), (std::vector<std::string>{"taken", "view.json"}));
    EXPECT_TRUE(fs::is_empty(folder / "taken"));
}

// A write that fails half-way (the file size limit, like a full disk) leaves the old file as it
// was: the partial text went to the temporary file, which is removed.
TEST(SettingsJson, FailedWriteLeavesTheOldFileIntact) {
    const fs::path folder = freshFolder("failed_write");
    const std::string path = (folder / "view.json").string();
    SavedView good;
    good.settings.width = 321;
    saveSavedView(path, good);
    const std::string goodText = readText(path);
    ASSERT_LT(goodText.size(), 4096u);

    SavedView big = everyFieldSet();
    for (int i = 0; i < 200; ++i) big.lights->push_back((*big.lights)[size_t(i) % 6]);
    ASSERT_GT(savedViewToJson(big).size(), 16384u);

    rlimit old{};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
    rlimit small = old;
    small.rlim_cur = 4096;
    const auto oldHandler = std::signal(SIGXFSZ, SIG_IGN);  // write() fails with EFBIG instead
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    std::string msg = errorOf([&] { saveSavedView(path, big); });
    setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, oldHandler);

    EXPECT_THAT(msg, HasSubstr(path + ": cannot write"));
    EXPECT_EQ(readText(path), goodText);
    EXPECT_EQ(loadSavedView(path).settings.width, 321);
    EXPECT_EQ(filesIn(folder), std::vector<std::string>{"view.json"});
}

TEST(SettingsJson, ASmoothSpotConeNeedsInnerBelowOuter) {
    EXPECT_THAT(
        parseError(R"({"lights": [{"type": "spot", "inner_deg": 50, "outer_deg": 30}]})"),
        HasSubstr("view.json: lights[0].outer_deg: expected inner_deg < outer_deg for the smooth "
                  "cone, got inner_deg 50 and outer_deg 30"));
    EXPECT_THAT(parseError(R"({"lights": [{"type": "spot", "inner_deg": 45}]})"),
                HasSubstr("lights[0].inner_deg: expected inner_deg < outer_deg"));
    // The OpenGL cone has no inner angle to compare.
    EXPECT_NO_THROW(parseSavedViewJson(
        R"({"lights": [{"type": "spot", "cone": "opengl", "inner_deg": 50, "outer_deg": 30}]})",
        "view.json"));
}

TEST(SettingsJson, ThreadsAreBounded) {
    EXPECT_THAT(parseError(R"({"settings": {"threads": 2147483647}})"),
                HasSubstr("settings.threads: expected an integer in [0, 1024], got 2147483647"));
    EXPECT_THAT(parseError(R"({"settings": {"threads": -1}})"),
                HasSubstr("settings.threads: expected an integer in [0, 1024], got -1"));
}

TEST(SettingsJson, ARelativeSceneIsRelativeToTheViewsFolder) {
    const fs::path folder = freshFolder("relative_scene");
    fs::create_directories(folder / "views");
    const std::string path = (folder / "views" / "view.json").string();
    {
        std::ofstream out(path);
        out << R"({"scene": "../scenes/room.toml"})";
    }
    EXPECT_EQ(fs::path(loadSavedView(path).scene),
              (folder / "scenes" / "room.toml").lexically_normal());
    // Built-in names and absolute paths stay as they are.
    {
        std::ofstream out(path);
        out << R"({"scene": "builtin:cube"})";
    }
    EXPECT_EQ(loadSavedView(path).scene, "builtin:cube");
    // Saving writes a scene file relative to the view's folder, so the pair can move together.
    SavedView view;
    view.scene = (folder / "scenes" / "room.toml").string();
    saveSavedView(path, view);
    EXPECT_THAT(readText(path), HasSubstr(R"("scene": "../scenes/room.toml")"));
    EXPECT_EQ(fs::path(loadSavedView(path).scene), fs::path(view.scene).lexically_normal());
}

}  // namespace
}  // namespace lucerna
