// The memory budget (core/memory_budget.h) and the estimates behind it
// (render/memory_estimate.h): sizes parse and print, a frame, shadow maps, textures and
// procedural meshes above the budget are refused before allocating, naming the field and the
// estimate, and the estimate of a rendered frame matches what its buffers hold.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "core/error.h"
#include "core/memory_budget.h"
#include "io/scene_loader.h"
#include "render/memory_estimate.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "support/test_util.h"

namespace lucerna {
namespace {

using test::errorOf;
using test::ScopedBudget;

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

TEST(MemoryBudget, SizesParseInPowersOf1024) {
    EXPECT_EQ(memory::parseSize("0"), 0u);
    EXPECT_EQ(memory::parseSize("1000"), 1000u);
    EXPECT_EQ(memory::parseSize("64K"), 65536u);
    EXPECT_EQ(memory::parseSize("512M"), size_t(512) << 20);
    EXPECT_EQ(memory::parseSize("4G"), size_t(4) << 30);
    EXPECT_EQ(memory::parseSize("4GiB"), size_t(4) << 30);
    EXPECT_EQ(memory::parseSize("1.5g"), size_t(3) << 29);
    EXPECT_EQ(memory::parseSize("2TB"), size_t(2) << 40);
    for (const char* bad : {"", "G", "-1", "12Q", "1e400", "nan", "4 G", "99999999999T"})
        EXPECT_TRUE(contains(errorOf([&] { memory::parseSize(bad); }), "expected a size")) << bad;
    EXPECT_EQ(memory::formatBytes(17), "17 B");
    EXPECT_EQ(memory::formatBytes(size_t(12) << 30), "12.0 GiB");
    EXPECT_EQ(memory::formatBytes(size_t(3) << 19), "1.5 MiB");
}

TEST(MemoryBudget, DefaultIsHalfThePhysicalMemory) {
    const size_t d = memory::defaultBudget();
    EXPECT_GT(d, size_t(64) << 20);
    EXPECT_LT(d, size_t(1) << 50);
}

TEST(MemoryBudget, FrameAboveTheBudgetIsRefusedNamingTheSize) {
    const ScopedBudget budget(size_t(2) << 30);
    Scene scene = makeBuiltinScene("cube");
    RenderSettings s;
    s.width = s.height = 16384;
    s.pipeline = PipelineKind::Deferred;
    Renderer r(1);
    const std::string message = errorOf([&] { r.render(scene, s); });
    EXPECT_TRUE(contains(message, "render.width × render.height = 16384×16384 needs")) << message;
    EXPECT_TRUE(contains(message, "GiB for the frame buffer, the G-buffer and the image"))
        << message;
    EXPECT_TRUE(contains(message, "the budget is 2.0 GiB (--max-memory)")) << message;
}

TEST(MemoryBudget, PointLightShadowMapsCountSixFaces) {
    const ScopedBudget budget(size_t(4) << 30);
    Scene scene = makeBuiltinScene("spheres");
    RenderSettings s;
    s.width = 64, s.height = 64;
    s.shadows = ShadowTechnique::Map;
    s.shadowOptions.mapSize = 16384;
    scene.lights.assign(3, scene.lights.front());
    for (Light& l : scene.lights) l.shape = PointLight{{0, 3, 0}};
    const MemoryEstimate e = estimateMemory(scene, s);
    // 3 lights × 6 faces × 16384² × 4 bytes, and one view's 21-byte raster target.
    EXPECT_EQ(e.largest()->bytes, size_t(18) * (size_t(1) << 30) + size_t(21) * (size_t(1) << 28));
    Renderer r(1);
    const std::string message = errorOf([&] { r.render(scene, s); });
    EXPECT_TRUE(contains(message, "render.shadow_options.map_size = 16384 (--shadow-map-size)"))
        << message;
    EXPECT_TRUE(contains(message, "3 of them cube maps of 6 faces")) << message;
    EXPECT_TRUE(contains(message, "for 18 shadow map view(s)")) << message;
}

TEST(MemoryBudget, EstimateMatchesTheFrameBuffersItCounts) {
    // The frame buffer the renderer reports (FrameStats::memory) is what the estimate counts.
    Scene scene = makeBuiltinScene("demo");
    RenderSettings s;
    s.width = 320, s.height = 200;
    Renderer r(1);
    const Frame f = r.render(scene, s);
    size_t framebuffer = 0;
    for (const auto& [name, bytes] : f.stats.memory)
        if (name == "framebuffer") framebuffer = bytes;
    // 5 × 4 tiles of 64² pixels × 21 bytes, plus the image (16 bytes) and its encoding (12).
    EXPECT_EQ(framebuffer, size_t(5 * 4 * 4096 * 21));
    EXPECT_EQ(estimateMemory(scene, s).items.front().bytes, framebuffer + size_t(320 * 200 * 28));
}

TEST(MemoryBudget, ProceduralMeshesAreCheckedBeforeGenerating) {
    // One sphere of 4096 × 4096 segments: 0.9 GiB, refused in microseconds under 64 MiB.
    {
        const ScopedBudget budget(size_t(64) << 20);
        const std::string message = errorOf([] {
            parseTomlScene("[[objects]]\nshape = \"sphere\"\nsegments = 4096\nrings = 4096\n",
                           "big.toml");
        });
        EXPECT_TRUE(contains(message, "big.toml:")) << message;
        EXPECT_TRUE(contains(message, "segments × objects[0].rings = 4096×4096 needs")) << message;
        EXPECT_TRUE(contains(message, "the budget is 64.0 MiB (--max-memory)")) << message;
    }
    // Three of 512 × 512 (14 MiB each) under 32 MiB: the third is refused, the sum counted.
    {
        const ScopedBudget budget(size_t(32) << 20);
        std::string toml;
        for (int i = 0; i < 3; ++i)
            toml += "[[objects]]\nshape = \"sphere\"\nsegments = 512\nrings = 512\n";
        const std::string message = errorOf([&] { parseTomlScene(toml, "three.toml"); });
        EXPECT_TRUE(contains(message, "objects[2].segments")) << message;
    }
    // Planes and tori as well.
    const ScopedBudget budget(size_t(1) << 20);
    EXPECT_TRUE(contains(errorOf([] {
                             parseTomlScene("[[objects]]\nshape = \"plane\"\ndivisions = 1024\n",
                                            "p.toml");
                         }),
                         "divisions = 1024 needs"));
    EXPECT_TRUE(contains(errorOf([] {
                             parseTomlScene(
                                 "[[objects]]\nshape = \"torus\"\nsegments = 4096\nsides = 64\n",
                                 "t.toml");
                         }),
                         "sides = 4096×64 needs"));
}

TEST(MemoryBudget, TexturesAndTheirChainsAreCounted) {
    Scene scene = makeBuiltinScene("cube");
    Texture t;
    t.path = "big.png";
    t.image = Image(1024, 1024);
    scene.textures.push_back(t);
    RenderSettings s;
    s.width = 64, s.height = 64;
    const MemoryEstimate e = estimateMemory(scene, s);
    bool found = false;
    for (const MemoryItem& i : e.items)
        if (contains(i.what, "the largest big.png of 1024×1024")) {
            found = true;
            EXPECT_EQ(i.bytes, size_t(16) * (1 << 20) + size_t(16) * 1398101);
        }
    EXPECT_TRUE(found);
}

TEST(MemoryBudget, BuiltinScenesEstimatesArePrinted) {
    // The figures of the note (docs): each built-in scene at its own settings, by item.
    for (const std::string& name : builtinSceneNames()) {
        const LoadedScene loaded = loadScene("builtin:" + name);
        const MemoryEstimate e = estimateMemory(loaded.scene, loaded.settings);
        std::printf("%s: %s\n", name.c_str(), memory::formatBytes(e.total()).c_str());
        for (const MemoryItem& i : e.items)
            std::printf("  %s: %s (%s)\n", i.what.c_str(), memory::formatBytes(i.bytes).c_str(),
                        i.purpose.c_str());
        EXPECT_GT(e.total(), 0u);
    }
    // Two variants: the deferred pipeline's G-buffer, shadow maps.
    LoadedScene demo = loadScene("builtin:demo");
    demo.settings.pipeline = PipelineKind::Deferred;
    std::printf("demo, deferred: %s\n",
                memory::formatBytes(estimateMemory(demo.scene, demo.settings).total()).c_str());
    LoadedScene spheres = loadScene("builtin:spheres");
    spheres.settings.shadows = ShadowTechnique::Map;
    std::printf(
        "spheres, shadow maps: %s\n",
        memory::formatBytes(estimateMemory(spheres.scene, spheres.settings).total()).c_str());
}

}  // namespace
}  // namespace lucerna
