// TOML scene files (src/io/toml_scene.cpp, docs/scene-format.md): a file with every section
// loads to the expected scene, defaults are the scene model's, and each kind of bad input fails
// with an Error naming the file, line:column, the field and what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <variant>

#include "core/error.h"
#include "io/scene_loader.h"
#include "scene/light_generator.h"
#include "support/golden.h"
#include "support/test_util.h"

namespace lucerna {
namespace {

using ::testing::HasSubstr;

using test::errorOf;

std::string parseError(const std::string& text) {
    return errorOf([&] { parseTomlScene(text, "bad.toml"); });
}

// A camera, so that snippets below fail only for what they test.
const std::string kCamera = "[camera]\neye = [0, 0, 5]\n";

using test::expectNear;

const Object& objectNamed(const Scene& scene, const std::string& name) {
    return test::named(scene.objects, name);
}

const Light& lightNamed(const Scene& scene, const std::string& name) {
    return test::named(scene.lights, name);
}

const Material& materialNamed(const Scene& scene, const std::string& name) {
    return test::named(scene.materials, name);
}

TEST(TomlScene, FullFileLoadsEverySection) {
    const LoadedScene loaded = loadTomlScene(test::testDataPath("io/full.toml"));
    const Scene& s = loaded.scene;
    EXPECT_EQ(s.name, "full");
    expectNear(s.ambient, {0.05f, 0.06f, 0.07f});
    expectNear(s.background, Vec3f{0.25f});

    // [render]
    EXPECT_EQ(loaded.settings.width, 320);
    EXPECT_EQ(loaded.settings.height, 200);
    EXPECT_EQ(loaded.settings.view, DebugView::Normal);
    EXPECT_EQ(loaded.settings.encoding, Encoding::Linear);

    // Cameras: two from the file, then the glTF mesh's two; active_camera by name.
    ASSERT_EQ(s.cameras.size(), 4u);
    EXPECT_EQ(s.cameras[0].name, "main");
    EXPECT_EQ(s.cameras[0].projection, Camera::Projection::Perspective);
    expectNear(s.cameras[0].eye, {0, 2, 8});
    EXPECT_FLOAT_EQ(s.cameras[0].fovYDeg, 60.0f);
    EXPECT_FLOAT_EQ(s.cameras[0].zNear, 0.5f);
    EXPECT_FLOAT_EQ(s.cameras[0].zFar, 200.0f);
    EXPECT_EQ(s.cameras[1].name, "side");
    EXPECT_EQ(s.cameras[1].projection, Camera::Projection::Orthographic);
    EXPECT_FLOAT_EQ(s.cameras[1].orthoHeight, 6.0f);
    EXPECT_FLOAT_EQ(s.cameras[1].zNear, -1.0f);
    EXPECT_EQ(s.cameras[2].name, "cam");
    EXPECT_EQ(s.activeCamera, 1);

    // [fog]; density keeps the model's default.
    EXPECT_EQ(s.fog.mode, Fog::Mode::Linear);
    EXPECT_EQ(s.fog.distance, Fog::Distance::Radial);
    expectNear(s.fog.color, {0.5f, 0.6f, 0.7f});
    EXPECT_FLOAT_EQ(s.fog.start, 5.0f);
    EXPECT_FLOAT_EQ(s.fog.end, 50.0f);
    EXPECT_FLOAT_EQ(s.fog.density, Fog{}.density);

    // Materials.
    const Material& floor = materialNamed(s, "floor");
    expectNear(floor.diffuse, Vec3f{0.5f});
    expectNear(floor.specular, Vec3f{0.2f});
    EXPECT_FLOAT_EQ(floor.shininess, 16.0f);
    EXPECT_EQ(floor.mapping, TextureMapping::Planar);
    ASSERT_TRUE(floor.diffuseMap.present());
    EXPECT_EQ(floor.diffuseMap.wrap, TextureWrap::Clamp);
    EXPECT_EQ(floor.diffuseMap.scale, Vec2f(4, 4));
    EXPECT_EQ(floor.diffuseMap.offset, Vec2f(0.5f, 0));
    EXPECT_FALSE(floor.specularMap.present());
    const Material& glass = materialNamed(s, "glass");
    expectNear(glass.ambient, Vec3f{0.0f});
    expectNear(glass.emission, {0.01f, 0.02f, 0.03f});
    EXPECT_FLOAT_EQ(glass.reflectivity, 0.3f);
    EXPECT_NEAR(glass.opacity, 0.4f, 1e-6f);  // transparency = 0.6
    EXPECT_FLOAT_EQ(glass.ior, 1.5f);
    EXPECT_TRUE(glass.doubleSided);
    // Textures are shared by path and encoding: floor's diffuse map and glass's emission map
    // are one sRGB texture, glass's specular map the linear one; the OBJ's MTL names the same
    // file, the glTF embeds one more.
    ASSERT_TRUE(glass.specularMap.present() && glass.emissionMap.present());
    EXPECT_EQ(glass.emissionMap.texture, floor.diffuseMap.texture);
    EXPECT_NE(glass.specularMap.texture, floor.diffuseMap.texture);
    EXPECT_TRUE(s.textures[size_t(floor.diffuseMap.texture)].srgb);
    EXPECT_FALSE(s.textures[size_t(glass.specularMap.texture)].srgb);
    EXPECT_EQ(s.textures.size(), 3u);
    EXPECT_EQ(s.textures[size_t(floor.diffuseMap.texture)].image.width(), 2);

    // Objects: six shapes, the OBJ's two parts (material overridden), the glTF's triangle.
    ASSERT_EQ(s.objects.size(), 9u);
    EXPECT_EQ(s.objects[0].name, "floor");
    EXPECT_EQ(s.materials[size_t(s.objects[0].material)].name, "floor");
    EXPECT_EQ(s.meshes[size_t(s.objects[0].mesh)].triangleCount(), 2u * 4 * 4);
    // crate: T·Rz·Ry·Rx·S with rotate = [90, 90, 0] and scale 2: (0, 1, 0) → (0, 2, 0) →
    // Rx(90) (0, 0, 2) → Ry(90) (2, 0, 0) → + (1, 2, 3).
    const Object& crate = objectNamed(s, "crate");
    expectNear(crate.worldFromObject.point({0, 1, 0}), {3, 2, 3});
    EXPECT_EQ(s.materials[size_t(crate.material)].name, "default");
    expectNear(objectNamed(s, "ball").worldFromObject.point({0, 0, 0}), {4, 5, 6});
    expectNear(objectNamed(s, "pipe").worldFromObject.point({1, 1, 1}), {1, 2, 1});
    EXPECT_EQ(s.meshes[size_t(objectNamed(s, "ring").mesh)].triangleCount(), 2u * 16 * 8);
    const Object& red = objectNamed(s, "thing/two_materials/red");
    EXPECT_EQ(s.materials[size_t(red.material)].name, "glass");  // the override
    expectNear(red.worldFromObject.point({0, 0, 0}), {0, 0, -3});
    EXPECT_EQ(objectNamed(s, "gltf/tri").name, "gltf/tri");

    // Lights: the glTF's four (loaded with the objects), the file's six, 50 generated.
    ASSERT_EQ(s.lights.size(), 4u + 6u + 50u);
    const Light& dir = s.lights[4];  // "sun"; the glTF's own "sun" is lights[0]
    EXPECT_EQ(dir.name, "sun");
    ASSERT_TRUE(std::holds_alternative<DirectionalLight>(dir.shape));
    expectNear(std::get<DirectionalLight>(dir.shape).direction, {0, -1, 0});
    expectNear(dir.diffuse, {1, 0.9f, 0.8f});
    expectNear(dir.specular, {1, 0.9f, 0.8f});
    EXPECT_FLOAT_EQ(dir.intensity, 0.5f);
    EXPECT_FALSE(dir.castsShadows);
    const Light& bulb = s.lights[5];
    ASSERT_TRUE(std::holds_alternative<PointLight>(bulb.shape));
    expectNear(std::get<PointLight>(bulb.shape).position, {1, 2, 3});
    expectNear(bulb.ambient, Vec3f{0.1f});
    expectNear(bulb.diffuse, {1, 0, 0});
    expectNear(bulb.specular, {0, 1, 0});
    EXPECT_EQ(bulb.attenuation.model, Attenuation::Model::Polynomial);
    EXPECT_FLOAT_EQ(bulb.attenuation.constant, 1.0f);
    EXPECT_FLOAT_EQ(bulb.attenuation.linear, 0.5f);
    EXPECT_FLOAT_EQ(bulb.attenuation.quadratic, 0.25f);
    EXPECT_FLOAT_EQ(bulb.attenuation.range, 12.0f);
    const SpotLight& gl = std::get<SpotLight>(lightNamed(s, "gl-spot").shape);
    EXPECT_EQ(gl.cone, SpotLight::Cone::OpenGL);
    EXPECT_FLOAT_EQ(gl.cutoffDeg, 30.0f);
    EXPECT_FLOAT_EQ(gl.exponent, 8.0f);
    EXPECT_EQ(lightNamed(s, "gl-spot").attenuation.model, Attenuation::Model::InverseSquare);
    EXPECT_FALSE(lightNamed(s, "gl-spot").attenuation.finiteRange());
    const SpotLight& soft = std::get<SpotLight>(lightNamed(s, "soft-spot").shape);
    EXPECT_EQ(soft.cone, SpotLight::Cone::Smooth);  // inferred from inner/outer
    EXPECT_FLOAT_EQ(soft.innerDeg, 10.0f);
    EXPECT_FLOAT_EQ(soft.outerDeg, 25.0f);
    expectNear(soft.direction, normalize(Vec3f{1, -1, 0}));
    const AreaLight& panel = std::get<AreaLight>(lightNamed(s, "panel").shape);
    EXPECT_EQ(panel.shape, AreaLight::Shape::Rectangle);
    EXPECT_FLOAT_EQ(panel.halfWidth, 1.0f);
    EXPECT_FLOAT_EQ(panel.halfHeight, 0.5f);
    EXPECT_EQ(panel.samples, 8);
    EXPECT_TRUE(panel.twoSided);
    const AreaLight& disk = std::get<AreaLight>(lightNamed(s, "disk").shape);
    EXPECT_EQ(disk.shape, AreaLight::Shape::Disk);
    EXPECT_FLOAT_EQ(disk.radius, 0.3f);
    expectNear(disk.normal, {0, 0, -1});
}

TEST(TomlScene, LightGeneratorIsDeterministicAndMatchesGenerateLights) {
    const Scene s = loadTomlScene(test::testDataPath("io/full.toml")).scene;
    LightGeneratorSpec spec;
    spec.count = 50;
    spec.seed = 7;
    spec.bounds = {{-5, 0, -5}, {5, 3, 5}};
    spec.rangeMin = 1;
    spec.rangeMax = 2;
    spec.colorMin = Color3f{0.5f};
    spec.colorMax = Color3f{1.0f};
    spec.intensity = 2;
    spec.attenuation = Attenuation::Model::InverseSquare;
    const std::vector<Light> expected = generateLights(spec);
    ASSERT_EQ(expected.size(), 50u);
    ASSERT_EQ(s.lights.size(), 60u);
    for (size_t i = 0; i < expected.size(); ++i) {
        const Light& a = s.lights[10 + i];
        ASSERT_TRUE(std::holds_alternative<PointLight>(a.shape));
        EXPECT_EQ(std::get<PointLight>(a.shape).position,
                  std::get<PointLight>(expected[i].shape).position);
        EXPECT_EQ(a.diffuse, expected[i].diffuse);
        EXPECT_EQ(a.attenuation.range, expected[i].attenuation.range);
        EXPECT_EQ(a.attenuation.model, Attenuation::Model::InverseSquare);
        EXPECT_FLOAT_EQ(a.intensity, 2.0f);
    }
    // A different seed gives different lights.
    const Scene other = parseTomlScene(kCamera +
                                           "[[light_generators]]\ncount = 50\nseed = 8\n"
                                           "min = [-5, 0, -5]\nmax = [5, 3, 5]\n",
                                       "gen.toml")
                            .scene;
    ASSERT_EQ(other.lights.size(), 50u);
    EXPECT_NE(std::get<PointLight>(other.lights[0].shape).position,
              std::get<PointLight>(s.lights[10].shape).position);
}

TEST(TomlScene, DefaultsAreTheSceneModels) {
    const LoadedScene loaded = parseTomlScene("[camera]\n", "dir/minimal.toml");
    const Scene& s = loaded.scene;
    const Scene model;
    EXPECT_EQ(s.name, "minimal");  // the file's stem
    EXPECT_EQ(s.ambient, model.ambient);
    EXPECT_EQ(s.background, model.background);
    EXPECT_EQ(s.fog.mode, model.fog.mode);
    ASSERT_EQ(s.cameras.size(), 1u);
    const Camera camera;
    EXPECT_EQ(s.cameras[0].eye, camera.eye);
    EXPECT_EQ(s.cameras[0].fovYDeg, camera.fovYDeg);
    EXPECT_EQ(s.cameras[0].zFar, camera.zFar);
    EXPECT_TRUE(s.objects.empty());
    EXPECT_TRUE(s.lights.empty());
    const RenderSettings defaults;
    EXPECT_EQ(loaded.settings.width, defaults.width);
    EXPECT_EQ(loaded.settings.height, defaults.height);
    EXPECT_EQ(loaded.settings.view, defaults.view);
    EXPECT_EQ(loaded.settings.encoding, defaults.encoding);

    // A light with only a type gets the model's colours, intensity and attenuation.
    const Scene lit = parseTomlScene(kCamera + "[[lights]]\ntype = \"point\"\n", "l.toml").scene;
    ASSERT_EQ(lit.lights.size(), 1u);
    const Light light;
    EXPECT_EQ(lit.lights[0].diffuse, light.diffuse);
    EXPECT_EQ(lit.lights[0].intensity, light.intensity);
    EXPECT_EQ(lit.lights[0].attenuation.model, light.attenuation.model);
    EXPECT_EQ(lit.lights[0].name, "light0");

    // A shape without a material gets the model's default Material, or the file's "default".
    const Scene shaped = parseTomlScene(kCamera + "[[objects]]\nshape = \"box\"\n", "o.toml").scene;
    ASSERT_EQ(shaped.objects.size(), 1u);
    EXPECT_EQ(shaped.materials[size_t(shaped.objects[0].material)].diffuse, Material{}.diffuse);
    const Scene named = parseTomlScene(kCamera +
                                           "[[materials]]\nname = \"default\"\ndiffuse = 0.3\n"
                                           "[[objects]]\nshape = \"box\"\n",
                                       "o.toml")
                            .scene;
    EXPECT_EQ(named.materials.size(), 1u);
    EXPECT_EQ(named.materials[size_t(named.objects[0].material)].diffuse, Vec3f{0.3f});
}

TEST(TomlScene, EulerOrderIsXThenYThenZ) {
    // rotate = [x, y, z] is R = Rz·Ry·Rx: (0, 1, 0) → Rx(90) (0, 0, 1) → Ry(90) (1, 0, 0) →
    // Rz(90) (0, 1, 0). The reverse order would give (0, 0, 1).
    const Scene s =
        parseTomlScene(kCamera + "[[objects]]\nshape = \"box\"\nrotate = [90, 90, 90]\n", "r.toml")
            .scene;
    expectNear(s.objects[0].worldFromObject.point({0, 1, 0}), {0, 1, 0});
    expectNear(s.objects[0].worldFromObject.point({1, 0, 0}), {0, 0, -1});
    const Mat4f expected = rotate(90, {0, 0, 1}) * rotate(90, {0, 1, 0}) * rotate(90, {1, 0, 0});
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            EXPECT_NEAR(s.objects[0].worldFromObject.m[r][c], expected.m[r][c], 1e-6f);
}

TEST(TomlScene, ActiveCameraByIndexAndRenderOverridesApply) {
    const LoadedScene loaded = parseTomlScene(
        "active_camera = 1\n[render]\nwidth = 64\n[[cameras]]\n[[cameras]]\nname = \"b\"\n"
        "eye = [1, 2, 3]\n",
        "a.toml");
    EXPECT_EQ(loaded.scene.activeCamera, 1);
    EXPECT_EQ(loaded.scene.cameras[1].name, "b");
    const RenderSettings& settings = loaded.settings;
    EXPECT_EQ(settings.width, 64);
    EXPECT_EQ(settings.height, RenderSettings{}.height);  // not named in the file: the default
    EXPECT_EQ(settings.view, DebugView::Shaded);
}

TEST(TomlScene, RenderTableSetsPipelineAndShadows) {
    const LoadedScene loaded = parseTomlScene(
        "[render]\npipeline = \"forward-plus\"\nshadows = \"map\"\n"
        "fog.mode = \"exp2\"\nfog.color = [0.1, 0.2, 0.3]\n"
        "[render.shadow_options]\nmap_size = 512\npcf = 5\n"
        "constant_bias = 0.25\nslope_bias = 2\nnormal_bias = 1.5\nsoft_shadows = \"hard\"\n"
        "area_samples = 8\n"
        "[[cameras]]\n",
        "a.toml");
    RenderSettings settings = loaded.settings;
    EXPECT_EQ(settings.fog.mode, Fog::Mode::Exponential2);
    EXPECT_EQ(settings.fog.color, (Color3f{0.1f, 0.2f, 0.3f}));
    EXPECT_FALSE(settings.fog.density.has_value());
    EXPECT_EQ(settings.pipeline, PipelineKind::ForwardPlus);
    EXPECT_EQ(settings.shadows, ShadowTechnique::Map);
    EXPECT_EQ(settings.shadowOptions.mapSize, 512);
    EXPECT_EQ(settings.shadowOptions.pcf, 5);
    EXPECT_FLOAT_EQ(settings.shadowOptions.constantBias, 0.25f);
    EXPECT_FLOAT_EQ(settings.shadowOptions.slopeBias, 2.0f);
    EXPECT_FLOAT_EQ(settings.shadowOptions.normalBias, 1.5f);
    EXPECT_EQ(settings.shadowOptions.softShadows, SoftShadows::Hard);
    EXPECT_EQ(settings.shadowOptions.areaSamples, 8);
    settings.validate();
    // Bad values name the key and what was expected.
    const auto error = [](const std::string& render) {
        try {
            parseTomlScene("[render]\n" + render + "[[cameras]]\n", "bad.toml");
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_THAT(error("shadow_options.pcf = 4\n"),
                HasSubstr("bad.toml:1:1: [render]: shadow_options.pcf (--pcf): the PCF kernel "
                          "side must be odd"));
    EXPECT_THAT(error("shadows = \"soft\"\n"), HasSubstr("bad.toml:2:11: render.shadows:"));
    EXPECT_THAT(error("pipeline = \"tiled\"\n"), HasSubstr("render.pipeline:"));
    EXPECT_THAT(error("shadow_options.map_size = 8\n"),
                HasSubstr("render.shadow_options.map_size: expected an integer in [16, 16384]"));
    EXPECT_THAT(error("[render.shadow_options]\nconstant_bias = -1\n"),
                HasSubstr("render.shadow_options.constant_bias"));
    EXPECT_THAT(error("fog.mode = \"thick\"\n"),
                HasSubstr("render.fog.mode: unknown fog mode 'thick', expected one of: none, "
                          "linear, exp, exp2"));
    EXPECT_THAT(error("shadow_map_size = 512\n"),
                HasSubstr("render.shadow_map_size: unknown key in the [render] table"));
}

TEST(TomlScene, SyntaxErrorReportsLineAndColumn) {
    const std::string msg = parseError("name = \"x\"\nambient = [1, 2,\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:"));
    EXPECT_THAT(msg, HasSubstr("TOML syntax error"));
    EXPECT_THAT(parseError("a = 1\nb = = 2\n"), HasSubstr("bad.toml:2:"));
}

TEST(TomlScene, UnknownKeysAreErrors) {
    std::string msg = parseError("name = \"x\"\nobjetcs = []\n" + kCamera);
    EXPECT_THAT(msg, HasSubstr("bad.toml:2:1: objetcs: unknown key at the top level"));
    EXPECT_THAT(msg, HasSubstr("objects"));  // the valid keys are listed

    msg = parseError(kCamera + "[[lights]]\ntype = \"point\"\ncolour = [1, 1, 1]\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:5:1: lights[0].colour: unknown key for a point light"));
    EXPECT_THAT(msg, HasSubstr("color"));

    // A parameter of another shape is unknown here.
    msg = parseError(kCamera + "[[objects]]\nshape = \"box\"\nrings = 4\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:5:1: objects[0].rings: unknown key for a box object"));
    EXPECT_THAT(msg, HasSubstr("extents"));

    msg = parseError("[camera]\nfov = 40\nzoom = 2\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:3:1: camera.zoom: unknown key for a perspective camera"));
    // An orthographic camera has `height`, not `fov`.
    msg = parseError("[camera]\nprojection = \"orthographic\"\nfov = 40\n");
    EXPECT_THAT(msg, HasSubstr("camera.fov: unknown key for an orthographic camera"));
}

TEST(TomlScene, UnknownNamesListTheValidOnes) {
    std::string msg = parseError(kCamera + "[[lights]]\ntype = \"pont\"\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:4:8: lights[0].type: unknown light type 'pont', "
                               "expected one of: directional, point, spot, area"));
    msg = parseError(kCamera + "[[lights]]\ntype = \"spot\"\ncone = \"hard\"\n");
    EXPECT_THAT(msg, HasSubstr("lights[0].cone: unknown spot cone 'hard', expected one of: "
                               "opengl, smooth"));
    msg = parseError(kCamera + "[[objects]]\nshape = \"cube\"\n");
    EXPECT_THAT(msg, HasSubstr("objects[0].shape: unknown shape 'cube'"));
    msg = parseError(kCamera + "[fog]\nmode = \"exp3\"\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:4:8: fog.mode: unknown fog mode 'exp3', expected one "
                               "of: none, linear, exp, exp2"));
    msg = parseError(kCamera + "[render]\nview = \"shadded\"\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:4:8: render.view:"));
    EXPECT_THAT(msg, HasSubstr("primitive-id"));
    msg = parseError(kCamera +
                     "[[materials]]\nname = \"m\"\n[[objects]]\nshape = \"box\"\n"
                     "material = \"n\"\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:7:12: objects[0].material: unknown material 'n', "
                               "expected one of: 'm'"));
    msg = parseError("active_camera = \"top\"\n" + kCamera);
    EXPECT_THAT(msg, HasSubstr("active_camera: unknown camera 'top', expected one of: 'camera'"));
    EXPECT_THAT(parseError("active_camera = 3\n" + kCamera),
                HasSubstr("active_camera: camera index 3 out of range"));
}

TEST(TomlScene, WrongTypesAndLengthsAreErrors) {
    std::string msg = parseError("[camera]\nfov = \"wide\"\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:2:7: camera.fov: expected a number in (0, 180), got a "
                               "string"));
    msg = parseError("[camera]\neye = [0, 1]\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:2:7: camera.eye: expected an array of 3 numbers [x, y, "
                               "z], got an array of 2 elements"));
    msg = parseError("[camera]\neye = [0, \"1\", 2]\n");
    EXPECT_THAT(msg, HasSubstr("camera.eye[1]: expected a finite number, got a string"));
    msg = parseError(kCamera + "[render]\nwidth = 640.5\n");
    EXPECT_THAT(msg, HasSubstr("render.width: expected an integer in [1, 16384], got a float"));
    msg = parseError("lights = 3\n" + kCamera);
    EXPECT_THAT(msg, HasSubstr("lights: expected an array of tables ([[lights]]), got an "
                               "integer"));
    msg = parseError(kCamera + "[[materials]]\nname = \"m\"\ndouble_sided = 1\n");
    EXPECT_THAT(msg, HasSubstr("materials[0].double_sided: expected a boolean"));
    msg = parseError(kCamera + "[[objects]]\nshape = \"box\"\nmatrix = [1, 0, 0]\n");
    EXPECT_THAT(msg, HasSubstr("objects[0].matrix: expected an array of 16 numbers"));
}

TEST(TomlScene, NonFiniteAndOutOfRangeNumbersAreErrors) {
    std::string msg = parseError(kCamera + "[[lights]]\ntype = \"point\"\nintensity = nan\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:5:13: lights[0].intensity: expected a number >= 0, got "
                               "nan"));
    msg = parseError("ambient = inf\n" + kCamera);
    EXPECT_THAT(msg, HasSubstr("ambient: expected a number >= 0, got inf"));
    msg = parseError(kCamera + "[[objects]]\nshape = \"box\"\ntranslate = [0, -inf, 0]\n");
    EXPECT_THAT(msg, HasSubstr("objects[0].translate[1]: expected a finite number, got -inf"));
    msg = parseError(kCamera + "[[objects]]\nshape = \"plane\"\nsize = 1e39\n");
    EXPECT_THAT(msg, HasSubstr("objects[0].size: expected a number > 0 that fits a 32-bit float"));
    msg = parseError(kCamera + "[[objects]]\nshape = \"plane\"\nsize = 1e-50\n");
    EXPECT_THAT(msg, HasSubstr("objects[0].size: expected a number > 0, got 1e-50"));
    msg = parseError(kCamera + "[[objects]]\nshape = \"plane\"\nsize = -1\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:5:8: objects[0].size: expected a number > 0, got -1"));
    msg = parseError(kCamera + "[[objects]]\nshape = \"sphere\"\nsegments = 2\n");
    EXPECT_THAT(msg, HasSubstr("objects[0].segments: expected an integer in [3, 4096], got 2"));
    msg = parseError(kCamera + "[[objects]]\nshape = \"torus\"\nsides = 1\n");
    EXPECT_THAT(msg, HasSubstr("objects[0].sides: expected an integer in [3, 4096], got 1"));
    msg = parseError(kCamera + "[[objects]]\nshape = \"box\"\nextents = [1, 0, 1]\n");
    EXPECT_THAT(msg, HasSubstr("objects[0].extents[1]: expected a number > 0, got 0"));
    msg = parseError(kCamera + "[[objects]]\nshape = \"box\"\nscale = 0\n");
    EXPECT_THAT(msg, HasSubstr("objects[0].scale: scale factors must be non-zero"));
    msg = parseError(kCamera + "[[materials]]\nname = \"m\"\nopacity = 1.5\n");
    EXPECT_THAT(msg, HasSubstr("materials[0].opacity: expected a number in [0, 1], got 1.5"));
    msg = parseError(kCamera + "[[lights]]\ntype = \"point\"\nrange = 0\n");
    EXPECT_THAT(msg, HasSubstr("lights[0].range: expected a number > 0, got 0"));
    msg = parseError(kCamera + "[fog]\nmode = \"linear\"\nstart = 10\nend = 5\n");
    EXPECT_THAT(msg, HasSubstr("fog.end: linear fog needs end > start"));
    msg = parseError(kCamera + "[[lights]]\ntype = \"spot\"\ninner = 30\nouter = 20\n");
    EXPECT_THAT(msg, HasSubstr("lights[0].outer: expected inner < outer"));
    msg = parseError(kCamera + "[[light_generators]]\ncount = -1\n");
    EXPECT_THAT(msg, HasSubstr("light_generators[0].count: expected an integer in [0, 1048576], "
                               "got -1"));
    msg = parseError(kCamera + "[[light_generators]]\nmin = [0, 0, 0]\nmax = [1, -1, 1]\n");
    EXPECT_THAT(msg, HasSubstr("light_generators[0].max: expected min <= max"));
}

TEST(TomlScene, ConflictingAndMissingKeysAreErrors) {
    std::string msg = parseError(kCamera + "[[lights]]\nname = \"x\"\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:3:1: lights[0]: a light needs a `type`"));
    msg = parseError(kCamera + "[[objects]]\nname = \"x\"\n");
    EXPECT_THAT(msg, HasSubstr("objects[0]: an object needs a `shape`"));
    msg = parseError(kCamera + "[[objects]]\nshape = \"box\"\nmesh = \"a.obj\"\n");
    EXPECT_THAT(msg, HasSubstr("objects[0].mesh: give either `shape` or `mesh`, not both"));
    msg = parseError(kCamera +
                     "[[objects]]\nshape = \"box\"\ntranslate = [1, 2, 3]\n"
                     "matrix = [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n");
    EXPECT_THAT(msg, HasSubstr("objects[0].translate: `matrix` and translate/rotate/scale are "
                               "exclusive"));
    msg = parseError(kCamera +
                     "[[objects]]\nshape = \"box\"\n"
                     "matrix = [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,1,1]\n");
    EXPECT_THAT(msg, HasSubstr("objects[0].matrix: expected an affine matrix"));
    msg = parseError(kCamera + "[[lights]]\ntype = \"point\"\ncolor = 1\ndiffuse = 1\n");
    EXPECT_THAT(msg, HasSubstr("lights[0].diffuse: `color` already sets diffuse and specular"));
    msg = parseError(kCamera + "[[lights]]\ntype = \"point\"\nlinear = 1\n");
    EXPECT_THAT(msg, HasSubstr("lights[0].linear: linear is a coefficient of attenuation = "
                               "\"polynomial\""));
    msg = parseError(kCamera + "[[lights]]\ntype = \"spot\"\ncutoff = 20\nouter = 30\n");
    EXPECT_THAT(msg, HasSubstr("lights[0]: cutoff/exponent (cone = \"opengl\") and inner/outer"));
    msg = parseError(kCamera + "[[lights]]\ntype = \"spot\"\ncone = \"smooth\"\ncutoff = 20\n");
    EXPECT_THAT(msg, HasSubstr("lights[0].cutoff: cutoff belongs to cone = \"opengl\""));
    msg = parseError(kCamera + "[[materials]]\nname = \"m\"\n[[materials]]\nname = \"m\"\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:6:8: materials[1].name: material 'm' is already "
                               "defined at bad.toml:3:1"));
    msg = parseError(kCamera + "[[materials]]\ndiffuse = 1\n");
    EXPECT_THAT(msg, HasSubstr("materials[0]: a material needs a non-empty `name`"));
    msg = parseError("[camera]\n[[cameras]]\n");
    EXPECT_THAT(msg, HasSubstr("cameras: give either one [camera] table or [[cameras]]"));
    msg = parseError(kCamera + "[[materials]]\nname = \"m\"\nopacity = 0.5\ntransparency = 0.5\n");
    EXPECT_THAT(msg, HasSubstr("materials[0].transparency: opacity and transparency"));
}

TEST(TomlScene, NoCameraAndBadCameraAreErrors) {
    EXPECT_THAT(parseError("name = \"x\"\n"), HasSubstr("bad.toml: the scene has no camera"));
    const std::string msg = parseError("[camera]\neye = [1, 2, 3]\ntarget = [1, 2, 3]\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:1:1: camera: camera 'camera' has eye == target"));
}

TEST(TomlScene, MissingFilesAndUnknownExtensionsAreErrors) {
    std::string msg = parseError(kCamera + "[[objects]]\nmesh = \"nothere.obj\"\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:4:8: objects[0].mesh: mesh file 'nothere.obj' "
                               "(resolved to 'nothere.obj'): file not found"));
    msg = parseError(kCamera + "[[objects]]\nmesh = \"model.ply\"\n");
    EXPECT_THAT(msg, HasSubstr("objects[0].mesh: unsupported mesh file extension '.ply' in "
                               "'model.ply', expected .obj, .gltf or .glb"));
    msg = parseError(kCamera + "[[materials]]\nname = \"m\"\ndiffuse_map = \"nothere.png\"\n");
    EXPECT_THAT(msg, HasSubstr("bad.toml:5:15: materials[0].diffuse_map: texture file "
                               "'nothere.png' (resolved to "));
    EXPECT_THAT(msg, HasSubstr("nothere.png'): file not found"));
    // A folder where a texture file should be says so.
    msg = parseError(kCamera + "[[materials]]\nname = \"m\"\ndiffuse_map = \".\"\n");
    EXPECT_THAT(msg, HasSubstr("is a directory, expected a file"));
    msg = errorOf([] { loadTomlScene(test::testDataPath("io/does-not-exist.toml")); });
    EXPECT_THAT(msg, HasSubstr("does-not-exist.toml: file not found"));
    // An error inside a referenced mesh file names both files.
    const std::string bad = test::testOutputPath("io_toml/bad_mesh.obj");
    {
        std::FILE* f = std::fopen(bad.c_str(), "wb");
        ASSERT_NE(f, nullptr);
        std::fputs("v 0 0 0\nv 1 0 0\nf 1 2 3\n", f);
        std::fclose(f);
    }
    msg = errorOf([&] {
        parseTomlScene(kCamera + "[[objects]]\nmesh = \"bad_mesh.obj\"\n",
                       test::testOutputPath("io_toml/scene.toml"));
    });
    EXPECT_THAT(msg, HasSubstr("scene.toml:4:8: objects[0].mesh:"));
    EXPECT_THAT(msg, HasSubstr("bad_mesh.obj:3:"));
}

TEST(TomlScene, LoadSceneDispatchesOnPrefixAndExtension) {
    EXPECT_EQ(loadScene(test::testDataPath("io/full.toml")).scene.name, "full");
    EXPECT_FALSE(loadScene("builtin:demo").scene.objects.empty());
    const std::string msg = errorOf([] { loadScene("scene.fbx"); });
    EXPECT_THAT(msg, HasSubstr("scene.fbx: unrecognised scene extension '.fbx'"));
    EXPECT_THAT(msg, HasSubstr("builtin:NAME"));
    EXPECT_THAT(msg, HasSubstr(".toml"));
    EXPECT_THAT(msg, HasSubstr(".gltf"));
    EXPECT_THAT(msg, HasSubstr(".obj"));
    EXPECT_THAT(errorOf([] { loadScene("builtin:nope"); }), HasSubstr("nope"));
}

}  // namespace
}  // namespace lucerna
