// Golden images (DESIGN §6): the demo scene's views, the shading frequencies, each light type and
// each fog mode; small renders compared with tests/golden/*.png. Tolerance: at most 0.1% of pixels
// may differ by more than 2/255. Approve new goldens with tools/approve-goldens after looking at
// them.
#include <gtest/gtest.h>

#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "scene/primitives.h"
#include "scene/scene_builder.h"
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
    test::GoldenResult g = test::compareWithGolden(f.image, name, {2, 0.001}, f.encoding);
    EXPECT_TRUE(g.passed) << g.message;
}

}  // namespace

TEST(Golden, DemoDepth) {
    expectGolden("demo", DebugView::Depth, "demo_depth");
}
TEST(Golden, DemoNormal) {
    expectGolden("demo", DebugView::Normal, "demo_normal");
}
TEST(Golden, DemoPrimitiveId) {
    expectGolden("demo", DebugView::PrimitiveId, "demo_primitive_id");
}

// The illumination model at each shading frequency: three spheres over a plane.
TEST(Golden, SpheresFlat) {
    expectGolden("spheres", DebugView::Shaded, "spheres_flat", ShadingMode::Flat);
}
TEST(Golden, SpheresGouraud) {
    expectGolden("spheres", DebugView::Shaded, "spheres_gouraud", ShadingMode::Gouraud);
}
TEST(Golden, SpheresPhong) {
    expectGolden("spheres", DebugView::Shaded, "spheres_phong", ShadingMode::Phong);
}
TEST(Golden, DemoShaded) {
    expectGolden("demo", DebugView::Shaded, "demo_shaded");
}

// ---------------------------------------------------------------------------------------------
// One golden per light type and per fog mode: a sphere, a box and a torus on a plane,
// Phong shading, 320×180.
namespace {

Scene stage() {
    Scene s;
    s.ambient = Color3f{0.03f};
    s.background = {0.02f, 0.02f, 0.03f};
    const int floor =
        s.addMaterial(makePhongMaterial("floor", {0.6f, 0.6f, 0.6f}, Color3f{0.1f}, 16.0f));
    const int red =
        s.addMaterial(makePhongMaterial("red", {0.7f, 0.1f, 0.08f}, Color3f{0.7f}, 64.0f));
    const int blue =
        s.addMaterial(makePhongMaterial("blue", {0.1f, 0.2f, 0.7f}, Color3f{0.3f}, 16.0f));
    s.addObject(s.addMesh(makePlane(12.0f, 24)), floor, Mat4f::identity(), "floor");
    s.addObject(s.addMesh(makeSphere(0.7f, 48, 24)), red, translate({0.6f, 0.7f, 0}), "sphere");
    s.addObject(s.addMesh(makeBox({0.9f, 0.9f, 0.9f})), blue,
                translate({-1.4f, 0.45f, 0.4f}) * rotate(25.0f, {0, 1, 0}), "box");
    Camera c;
    c.eye = {0.4f, 2.3f, 4.2f};
    c.target = {-0.3f, 0.45f, 0};
    c.zNear = 0.1f;
    c.zFar = 40.0f;
    s.cameras.push_back(c);
    return s;
}

Light light(LightShape shape, Color3f color, float intensity) {
    Light l;
    l.shape = shape;
    l.setColor(color);
    l.intensity = intensity;
    return l;
}

void expectStageGolden(Scene s, const std::string& name) {
    Renderer r(2);
    RenderSettings rs;
    rs.width = 320;
    rs.height = 180;
    Frame f = r.render(s, rs);
    test::GoldenResult g = test::compareWithGolden(f.image, name, {2, 0.001}, f.encoding);
    EXPECT_TRUE(g.passed) << g.message;
}

Scene stageWithPointLight() {
    Scene s = stage();
    Light l = light(PointLight{{1.5f, 2.2f, 1.5f}}, {1.0f, 0.9f, 0.8f}, 6.0f);
    l.attenuation.model = Attenuation::Model::InverseSquare;
    s.lights.push_back(l);
    return s;
}

}  // namespace

TEST(Golden, LightDirectional) {
    Scene s = stage();
    s.lights.push_back(
        light(DirectionalLight{normalize(Vec3f{-0.5f, -1.0f, -0.4f})}, {1, 0.95f, 0.9f}, 1.0f));
    expectStageGolden(s, "light_directional");
}
TEST(Golden, LightPointWithRange) {
    Scene s = stage();
    Light l = light(PointLight{{0.0f, 1.6f, 1.2f}}, {1.0f, 0.8f, 0.5f}, 5.0f);
    l.attenuation.model = Attenuation::Model::InverseSquare;
    l.attenuation.range = 4.0f;  // the window ends in a visible circle on the floor
    s.lights.push_back(l);
    expectStageGolden(s, "light_point");
}
TEST(Golden, LightSpotOpenGL) {
    Scene s = stage();
    Light l = light(SpotLight{.position = {0.5f, 4.0f, 1.0f},
                              .direction = normalize(Vec3f{-0.2f, -1.0f, -0.3f}),
                              .cone = SpotLight::Cone::OpenGL,
                              .cutoffDeg = 25.0f,
                              .exponent = 8.0f},
                    {1.0f, 1.0f, 0.9f}, 1.0f);
    l.attenuation.model = Attenuation::Model::Polynomial;
    l.attenuation.constant = 0.5f;
    l.attenuation.linear = 0.1f;
    l.attenuation.quadratic = 0.02f;
    s.lights.push_back(l);
    expectStageGolden(s, "light_spot_opengl");
}
TEST(Golden, LightSpotSmooth) {
    Scene s = stage();
    Light l = light(SpotLight{.position = {-0.5f, 4.0f, 1.5f},
                              .direction = normalize(Vec3f{0.1f, -1.0f, -0.4f}),
                              .cone = SpotLight::Cone::Smooth,
                              .innerDeg = 10.0f,
                              .outerDeg = 28.0f},
                    {0.9f, 0.95f, 1.0f}, 14.0f);
    l.attenuation.model = Attenuation::Model::InverseSquare;
    s.lights.push_back(l);
    expectStageGolden(s, "light_spot_smooth");
}
TEST(Golden, LightAreaRectangle) {
    Scene s = stage();
    Light l = light(AreaLight{.shape = AreaLight::Shape::Rectangle,
                              .position = {0.0f, 2.5f, 0.5f},
                              .normal = {0, -1, 0},
                              .uAxis = {1, 0, 0},
                              .halfWidth = 1.5f,
                              .halfHeight = 0.4f,
                              .samples = 32},
                    {1.0f, 0.9f, 0.75f}, 10.0f);
    l.attenuation.model = Attenuation::Model::InverseSquare;
    s.lights.push_back(l);
    expectStageGolden(s, "light_area_rectangle");
}
TEST(Golden, LightAreaDisk) {
    Scene s = stage();
    Light l = light(AreaLight{.shape = AreaLight::Shape::Disk,
                              .position = {-0.8f, 2.0f, 1.5f},
                              .normal = normalize(Vec3f{0.3f, -1.0f, -0.4f}),
                              .uAxis = {1, 0, 0},
                              .radius = 0.8f,
                              .samples = 32},
                    {0.75f, 0.85f, 1.0f}, 8.0f);
    l.attenuation.model = Attenuation::Model::InverseSquare;
    s.lights.push_back(l);
    expectStageGolden(s, "light_area_disk");
}

// Fog: the point-lit stage in each mode, fog of a light grey that the background shares.
namespace {
Scene foggy(Fog::Mode mode, Fog::Distance distance = Fog::Distance::Plane) {
    Scene s = stageWithPointLight();
    s.fog.mode = mode;
    s.fog.distance = distance;
    s.fog.color = {0.45f, 0.47f, 0.5f};
    s.fog.start = 4.0f;
    s.fog.end = 10.0f;
    s.fog.density = mode == Fog::Mode::Exponential ? 0.12f : 0.11f;
    s.background = s.fog.color;
    return s;
}
}  // namespace
TEST(Golden, FogLinear) {
    expectStageGolden(foggy(Fog::Mode::Linear), "fog_linear");
}
TEST(Golden, FogExponential) {
    expectStageGolden(foggy(Fog::Mode::Exponential), "fog_exp");
}
TEST(Golden, FogExponentialSquared) {
    expectStageGolden(foggy(Fog::Mode::Exponential2), "fog_exp2");
}
TEST(Golden, FogLinearRadial) {
    expectStageGolden(foggy(Fog::Mode::Linear, Fog::Distance::Radial), "fog_linear_radial");
}
