// Exporting scenes as TOML (src/io/scene_writer.cpp, docs/scene-format.md "Exporting"): every
// built-in scene, an OBJ, a glTF and a TOML source export, load back and render the same
// image, bit for bit; what the format cannot hold is an Error; a failed export leaves the
// file it would have replaced as it was.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.h"
#include "io/scene_loader.h"
#include "io/scene_writer.h"
#include "io/settings_json.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "support/golden.h"

namespace lucerna {
namespace {

using ::testing::HasSubstr;

// Small frames: the atrium and the 1M-triangle scene stay within seconds on two cores.
RenderSettings smallFrame(RenderSettings s = {}) {
    s.width = 96;
    s.height = 64;
    s.threads = 2;
    return s;
}

// The number of pixels whose RGBA differs in any bit (exact equality: the exported numbers
// read back as the same floats, so the renderer sees the same input).
size_t differingPixels(const Image& a, const Image& b) {
    if (a.width() != b.width() || a.height() != b.height()) return size_t(-1);
    size_t n = 0;
    for (size_t i = 0; i < a.pixels().size(); ++i) {
        const Vec4f p = a.pixels()[i], q = b.pixels()[i];
        n += std::bit_cast<uint32_t>(p.x) != std::bit_cast<uint32_t>(q.x) ||
             std::bit_cast<uint32_t>(p.y) != std::bit_cast<uint32_t>(q.y) ||
             std::bit_cast<uint32_t>(p.z) != std::bit_cast<uint32_t>(q.z) ||
             std::bit_cast<uint32_t>(p.w) != std::bit_cast<uint32_t>(q.w);
    }
    return n;
}

std::string exportPath(const std::string& name) {
    const std::string dir = test::testOutputPath("export");
    std::filesystem::create_directories(dir);
    return dir + "/" + name + ".toml";
}

// Exports `scene`, loads the file back, and expects the same counts and the same image.
LoadedScene roundTrip(const Scene& scene, const RenderSettings& settings, const std::string& name) {
    const std::string path = exportPath(name);
    const SceneExport written = exportTomlScene(path, scene, settings, name);
    EXPECT_FALSE(written.files.empty());
    LoadedScene back = loadScene(path);
    const Scene& s = back.scene;
    EXPECT_EQ(s.objects.size(), scene.objects.size()) << name;
    EXPECT_EQ(s.triangleCount(), scene.triangleCount()) << name;
    // Objects that share a mesh share one OBJ file, and the loader one Mesh for it.
    EXPECT_LE(s.meshes.size(), scene.meshes.size()) << name;
    EXPECT_EQ(s.lights.size(), scene.lights.size()) << name;
    EXPECT_EQ(s.cameras.size(), scene.cameras.size()) << name;
    EXPECT_EQ(s.activeCamera, scene.activeCamera) << name;
    EXPECT_EQ(settingsToJson(back.settings), settingsToJson(settings)) << name;

    Renderer renderer(2);
    for (const ShadowTechnique shadows : {ShadowTechnique::None, ShadowTechnique::Map}) {
        RenderSettings frame = smallFrame(settings);
        frame.shadows = shadows;
        const Image expected = renderer.render(scene, frame).image;
        const Image actual = renderer.render(s, frame).image;
        EXPECT_TRUE(expected.allFinite()) << name;
        EXPECT_EQ(differingPixels(expected, actual), 0u)
            << name << " exported to " << path << " renders differently (shadows "
            << toString(shadows) << ")";
    }
    return back;
}

class BuiltinExport : public ::testing::TestWithParam<std::string> {};

TEST_P(BuiltinExport, RoundTripRendersTheSameImage) {
    const std::string name = GetParam();
    roundTrip(makeBuiltinScene(name), RenderSettings{}, "builtin-" + name);
}

INSTANTIATE_TEST_SUITE_P(EveryBuiltinScene, BuiltinExport, ::testing::ValuesIn(builtinSceneNames()),
                         [](const auto& p) {
                             std::string n = p.param;
                             for (char& c : n)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return n;
                         });

TEST(SceneExport, ObjSourceRoundTrips) {
    const LoadedScene obj = loadScene(test::testDataPath("io/obj/two_materials.obj"));
    roundTrip(obj.scene, obj.settings, "obj-two-materials");
}

TEST(SceneExport, GltfSourceRoundTrips) {
    const LoadedScene gltf = loadScene(test::testDataPath("io/lights.gltf"));
    roundTrip(gltf.scene, gltf.settings, "gltf-lights");
}

// full.toml has every section: 8-bit PNG textures, every light kind, generated lights, two
// cameras and a [render] table.
TEST(SceneExport, TomlSourceWithEveryFeatureRoundTrips) {
    const LoadedScene full = loadScene(test::testDataPath("io/full.toml"));
    const LoadedScene back = roundTrip(full.scene, full.settings, "toml-full");
    EXPECT_EQ(back.scene.textures.size(), full.scene.textures.size());
}

// A [render] table with a group (shadow_options) and the fog override (a colour among its
// values), a disk light with polynomial attenuation and an OpenGL spot cone.
TEST(SceneExport, RenderTableAndLightKindsRoundTrip) {
    const LoadedScene toml = parseTomlScene(R"(
[camera]
eye = [0, 1, 5]
[render]
pipeline = "deferred"
shadows = "map"
exposure = 0.3
[render.fog]
mode = "exp"
density = 0.1
color = [0.1, 0.2, 0.3]
[render.shadow_options]
pcf = 3
[[objects]]
shape = "sphere"
[[lights]]
type = "area"
shape = "disk"
position = [0, 3, 0]
radius = 0.4
samples = 4
attenuation = "polynomial"
constant = 1
linear = 0.2
range = 9
[[lights]]
type = "spot"
cone = "opengl"
cutoff = 20
exponent = 4
position = [1, 3, 0]
direction = [0, -1, 0.3]
)",
                                            "inline.toml");
    const LoadedScene back = roundTrip(toml.scene, toml.settings, "render-table");
    EXPECT_EQ(back.settings.pipeline, PipelineKind::Deferred);
    EXPECT_EQ(back.settings.shadowOptions.pcf, 3);
    ASSERT_TRUE(back.settings.fog.color.has_value());
    EXPECT_EQ(*back.settings.fog.color, (Color3f{0.1f, 0.2f, 0.3f}));
}

TEST(SceneExport, FloatTextReadsBackExactly) {
    for (const float f : {0.1f, 1.0f / 3.0f, 1e-38f, 3.4e38f, -0.0f, 0.0f, 16777216.0f, 1e20f,
                          123456789.0f, 0.55f}) {
        const std::string s = floatText(f);
        EXPECT_EQ(std::bit_cast<uint32_t>(float(std::stod(s))), std::bit_cast<uint32_t>(f)) << s;
    }
    EXPECT_EQ(floatText(0.1f), "0.1");
    EXPECT_EQ(floatText(-0.0f), "-0.0");
    EXPECT_THROW(floatText(std::numeric_limits<float>::infinity()), Error);
}

// Maps of one material with different uv scales are written as tables of their own.
TEST(SceneExport, MapsWithTheirOwnSamplingRoundTrip) {
    Scene scene = makeBuiltinScene("demo");
    Material& m = scene.materials[0];
    ASSERT_TRUE(m.diffuseMap.present());
    m.emissionMap = m.diffuseMap;
    m.emissionMap.scale = {2, 3};
    m.emissionMap.wrap = TextureWrap::Clamp;
    m.emission = Color3f{0.2f};
    const LoadedScene back = roundTrip(scene, RenderSettings{}, "own-sampling");
    const Material& b = back.scene.materials[0];
    EXPECT_EQ(b.diffuseMap.scale, m.diffuseMap.scale);
    EXPECT_EQ(b.emissionMap.scale, (Vec2f{2, 3}));
    EXPECT_EQ(b.emissionMap.wrap, TextureWrap::Clamp);
}

TEST(SceneExport, UnexpressibleTextureIsAnErrorAndLeavesTheOldFile) {
    Scene scene = makeBuiltinScene("demo");
    const std::string path = exportPath("unexpressible");
    exportTomlScene(path, scene, RenderSettings{}, "builtin:demo");
    std::stringstream before;
    before << std::ifstream(path).rdbuf();

    // Float texels with alpha below 1: PFM, the format for float texels, has no alpha.
    ASSERT_FALSE(scene.textures[0].image.is8Bit());
    scene.textures[0].image.floats().at(0, 0).w = 0.5f;
    try {
        exportTomlScene(path, scene, RenderSettings{}, "builtin:demo");
        ADD_FAILURE() << "expected an Error";
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("material 0 ('floor')"));
        EXPECT_THAT(e.what(), HasSubstr("alpha"));
    }
    std::stringstream after;
    after << std::ifstream(path).rdbuf();
    EXPECT_EQ(before.str(), after.str());
}

TEST(SceneExport, RefusesANameThatIsNotToml) {
    EXPECT_THROW(exportTomlScene(exportPath("x") + ".obj", makeBuiltinScene("cube"),
                                 RenderSettings{}, "builtin:cube"),
                 Error);
}

}  // namespace
}  // namespace lucerna
