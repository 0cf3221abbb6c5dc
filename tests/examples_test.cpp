// The scenes under examples/ (docs/examples.md): every *.toml loads and renders a frame that is
// finite and not blank, and each examples/builtin/NAME.toml still renders exactly what
// builtin:NAME renders, so the exported copies cannot go stale.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "io/scene_loader.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"

namespace lucerna {
namespace {

namespace fs = std::filesystem;

const std::string kExamples = LUCERNA_EXAMPLES_DIR;

std::vector<std::string> exampleFiles() {
    std::vector<std::string> files;
    if (!fs::is_directory(kExamples)) return files;
    for (const auto& entry : fs::recursive_directory_iterator(kExamples))
        if (entry.is_regular_file() && entry.path().extension() == ".toml")
            files.push_back(fs::relative(entry.path(), kExamples).generic_string());
    std::sort(files.begin(), files.end());
    return files;
}

std::string testName(std::string s) {
    for (char& c : s)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return s;
}

RenderSettings smallFrame(RenderSettings s) {
    s.width = 96;
    s.height = 54;
    s.threads = 2;
    return s;
}

class Example : public ::testing::TestWithParam<std::string> {};

// With the file's own [render] settings (shadows, pipeline, fog overrides), at a small size.
TEST_P(Example, LoadsAndRendersAFiniteNonBlankImage) {
    const LoadedScene loaded = loadScene(kExamples + "/" + GetParam());
    const Image image = Renderer(2).render(loaded.scene, smallFrame(loaded.settings)).image;
    ASSERT_TRUE(image.allFinite()) << GetParam();
    const Vec4f first = image.pixels()[0];
    const bool varies = std::any_of(image.pixels().begin(), image.pixels().end(), [&](Vec4f p) {
        return p.x != first.x || p.y != first.y || p.z != first.z;
    });
    EXPECT_TRUE(varies) << GetParam() << " renders a blank (single-colour) image";
}

INSTANTIATE_TEST_SUITE_P(EveryExampleFile, Example, ::testing::ValuesIn(exampleFiles()),
                         [](const auto& p) { return testName(p.param); });

class BuiltinExample : public ::testing::TestWithParam<std::string> {};

TEST_P(BuiltinExample, MatchesTheBuiltInScene) {
    const std::string name = GetParam();
    const std::string file = kExamples + "/builtin/" + name + ".toml";
    const std::string fix =
        "; run tools/export-examples to regenerate examples/builtin/ from the built-in scenes";
    if (!fs::exists(file)) {
        // Too large to commit (examples/builtin/README.md says how to export it).
        ASSERT_TRUE(name == "atrium" || name == "triangles-1m")
            << "examples/builtin/" << name << ".toml is missing" << fix;
        GTEST_SKIP() << "examples/builtin/" << name << ".toml is not committed (too large)";
    }
    const Scene builtin = makeBuiltinScene(name);
    const LoadedScene exported = loadScene(file);
    Renderer renderer(2);
    for (const ShadowTechnique shadows : {ShadowTechnique::None, ShadowTechnique::Map}) {
        RenderSettings s = smallFrame(exported.settings);
        s.shadows = shadows;
        const Image expected = renderer.render(builtin, s).image;
        const Image actual = renderer.render(exported.scene, s).image;
        ASSERT_EQ(expected.pixels().size(), actual.pixels().size());
        // The files were written by one build; another (the sanitizer preset's -O1, another
        // machine's instruction set) computes the built-in meshes' sines and normals with other
        // roundings, a few ulps apart, and a handful of edge pixels change. So: at most 0.5 % of
        // the pixels more than 1/255 apart. A stale file differs far more; that an export
        // renders bit for bit what it was exported from is scene_export_test's check.
        size_t differing = 0;
        for (size_t i = 0; i < expected.pixels().size(); ++i) {
            const Vec4f p = expected.pixels()[i], q = actual.pixels()[i];
            differing += std::max({std::abs(p.x - q.x), std::abs(p.y - q.y), std::abs(p.z - q.z)}) >
                         1.0f / 255.0f;
        }
        EXPECT_LE(differing, expected.pixels().size() / 200)
            << "examples/builtin/" << name << ".toml no longer renders what builtin:" << name
            << " renders (shadows " << toString(shadows) << ")" << fix;
    }
}

INSTANTIATE_TEST_SUITE_P(EveryBuiltinScene, BuiltinExample,
                         ::testing::ValuesIn(builtinSceneNames()),
                         [](const auto& p) { return testName(p.param); });

}  // namespace
}  // namespace lucerna
