// Golden images of the demo scene's debug views (DESIGN §6): small renders compared with
// tests/golden/*.png. Tolerance: at most 0.1% of pixels may differ by more than 2/255.
// Approve new goldens with tools/approve-goldens after looking at them.
#include <gtest/gtest.h>

#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "support/golden.h"

using namespace lucerna;

namespace {

void expectGolden(const char* scene, DebugView view, const std::string& name,
                  ShadingMode shading = ShadingMode::Phong) {
    Renderer r(2);
    RenderSettings s;
    s.width = 320;
    s.height = 180;
    s.view = view;
    s.shading = shading;
    Frame f = r.render(makeBuiltinScene(scene), s);
    test::GoldenResult g =
        test::compareWithGolden(f.image, name, {2, 0.001}, f.encoding);
    EXPECT_TRUE(g.passed) << g.message;
}

}  // namespace

TEST(Golden, DemoDepth) { expectGolden("demo", DebugView::Depth, "demo_depth"); }
TEST(Golden, DemoNormal) { expectGolden("demo", DebugView::Normal, "demo_normal"); }
TEST(Golden, DemoPrimitiveId) { expectGolden("demo", DebugView::PrimitiveId, "demo_primitive_id"); }

// The illumination model at each shading frequency (issue 3): three spheres over a plane.
TEST(Golden, SpheresFlat) {
    expectGolden("spheres", DebugView::Shaded, "spheres_flat", ShadingMode::Flat);
}
TEST(Golden, SpheresGouraud) {
    expectGolden("spheres", DebugView::Shaded, "spheres_gouraud", ShadingMode::Gouraud);
}
TEST(Golden, SpheresPhong) {
    expectGolden("spheres", DebugView::Shaded, "spheres_phong", ShadingMode::Phong);
}
TEST(Golden, DemoShaded) { expectGolden("demo", DebugView::Shaded, "demo_shaded"); }
