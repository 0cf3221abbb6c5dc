// glTF 2.0 (src/io/gltf_loader.cpp): tests/data/io/lights.gltf (node hierarchy, every
// KHR_lights_punctual type including a light without colour and a spot without `spot`, two
// cameras, a PBR material with an embedded texture) loads to the expected scene; a GLB built
// here loads like its .gltf twin; and each kind of broken file fails with an Error naming the
// file and what is wrong.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <variant>

#include "core/error.h"
#include "io/scene_loader.h"
#include "support/golden.h"
#include "support/test_gltf.h"
#include "support/test_util.h"

namespace lucerna {
namespace {

using ::testing::HasSubstr;
using Json = nlohmann::json;

using test::errorOf;
using test::TestGltf;

// Writes `bytes` to the test output folder and returns the path.
std::string writeFile(const std::string& name, const std::string& bytes) {
    return test::writeTestFile("io_gltf/" + name, bytes);
}

std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

std::string loadError(const std::string& name, const std::string& bytes) {
    const std::string path = writeFile(name, bytes);
    return errorOf([&] {
        Scene scene;
        loadGltfInto(scene, path, Mat4f::identity());
    });
}

using test::expectNear;

const Light& lightNamed(const Scene& scene, const std::string& name) {
    return test::named(scene.lights, name);
}

TEST(GltfLoader, LightsFileLoadsHierarchyMaterialLightsAndCameras) {
    Scene scene;
    std::vector<std::string> warnings;
    const std::vector<int> objects =
        loadGltfInto(scene, test::testDataPath("io/lights.gltf"), translate({0, 10, 0}), &warnings);

    // The LINES primitive is skipped with a warning; the TRIANGLES one becomes a mesh.
    ASSERT_EQ(objects.size(), 1u);
    ASSERT_EQ(scene.meshes.size(), 1u);
    bool warned = false;
    for (const std::string& w : warnings) warned |= w.find("LINES") != std::string::npos;
    EXPECT_TRUE(warned);
    const Object& tri = scene.objects[size_t(objects[0])];
    EXPECT_EQ(tri.name, "tri");
    // worldFromFile · T(0, 0, −5) · R_y(90°) · S(2): (1, 0, 0) → (2, 0, 0) → (0, 0, −2) →
    // (0, 0, −7) → (0, 10, −7).
    expectNear(tri.worldFromObject.point({1, 0, 0}), {0, 10, -7});
    expectNear(tri.worldFromObject.point({0, 1, 0}), {0, 12, -5});
    const Mesh& mesh = scene.meshes[size_t(tri.mesh)];
    EXPECT_EQ(mesh.triangleCount(), 1u);
    ASSERT_EQ(mesh.uvs.size(), 3u);
    EXPECT_EQ(mesh.uvs[1], Vec2f(1, 1));  // glTF (1, 0) with v flipped to Lucerna's lower left
    expectNear(mesh.normals[0], {0, 0, 1});

    // pbrMetallicRoughness → Phong (docs/scene-format.md).
    const Material& m = scene.materials[size_t(tri.material)];
    EXPECT_EQ(m.name, "gold");
    const Vec3f base{1.0f, 0.8f, 0.2f};
    expectNear(m.diffuse, base * 0.75f);
    expectNear(m.specular, lerp(Vec3f{0.04f}, base, 0.25f));
    expectNear(m.ambient, base);
    EXPECT_NEAR(m.shininess, 2.0f / std::pow(0.5f, 4.0f) - 2.0f, 1e-3f);  // 30
    expectNear(m.emission, Vec3f{0.2f, 0.4f, 0.6f});                      // × strength 2
    EXPECT_NEAR(m.reflectivity, 0.25f * 0.25f, 1e-6f);
    EXPECT_FLOAT_EQ(m.opacity, 0.5f);  // BLEND
    EXPECT_TRUE(m.doubleSided);
    EXPECT_FLOAT_EQ(m.ior, 1.5f);
    ASSERT_TRUE(m.diffuseMap.present());
    EXPECT_EQ(m.diffuseMap.wrap, TextureWrap::Clamp);
    const Texture& texture = scene.textures[size_t(m.diffuseMap.texture)];
    EXPECT_TRUE(texture.srgb);
    EXPECT_EQ(texture.image.width(), 2);
    EXPECT_NEAR(texture.image.texel(0, 0).x, 1.0f, 1e-6f);
    EXPECT_NEAR(texture.image.texel(1, 0).x, 0.0f, 1e-6f);

    // Lights: rig = worldFromFile · T(0, 0, −5) · T(1, 2, 3) = T(1, 12, −2).
    ASSERT_EQ(scene.lights.size(), 4u);
    const Light& sun = lightNamed(scene, "sun");
    ASSERT_TRUE(std::holds_alternative<DirectionalLight>(sun.shape));
    expectNear(std::get<DirectionalLight>(sun.shape).direction, {0, -1, 0});  // R_x(−90°)·(−z)
    EXPECT_EQ(sun.diffuse, Vec3f{1.0f});  // no colour in the file: white
    EXPECT_EQ(sun.specular, Vec3f{1.0f});
    EXPECT_FLOAT_EQ(sun.intensity, 3.0f);
    EXPECT_EQ(sun.attenuation.model, Attenuation::Model::None);
    const Light& bulb = lightNamed(scene, "bulb");
    ASSERT_TRUE(std::holds_alternative<PointLight>(bulb.shape));
    expectNear(std::get<PointLight>(bulb.shape).position, {1, 13, -2});
    expectNear(bulb.diffuse, {1, 0, 0});
    EXPECT_FLOAT_EQ(bulb.intensity, 5.0f);
    EXPECT_EQ(bulb.attenuation.model, Attenuation::Model::InverseSquare);
    EXPECT_FLOAT_EQ(bulb.attenuation.range, 10.0f);
    const Light& spot = lightNamed(scene, "spot");
    ASSERT_TRUE(std::holds_alternative<SpotLight>(spot.shape));
    const SpotLight& s = std::get<SpotLight>(spot.shape);
    EXPECT_EQ(s.cone, SpotLight::Cone::Smooth);
    EXPECT_NEAR(s.innerDeg, degrees(0.1f), 1e-4f);
    EXPECT_NEAR(s.outerDeg, degrees(0.5f), 1e-4f);
    expectNear(s.position, {1, 12, -2});
    expectNear(s.direction, {0, 0, -1});
    EXPECT_FALSE(spot.attenuation.finiteRange());  // no range: infinite
    // A spot light without its `spot` object: the glTF defaults 0 and π/4.
    const Light& plain = lightNamed(scene, "plainspot");
    ASSERT_TRUE(std::holds_alternative<SpotLight>(plain.shape));
    EXPECT_FLOAT_EQ(std::get<SpotLight>(plain.shape).innerDeg, 0.0f);
    EXPECT_NEAR(std::get<SpotLight>(plain.shape).outerDeg, 45.0f, 1e-4f);
    EXPECT_EQ(plain.diffuse, Vec3f{1.0f});

    // Cameras look down their node's −z.
    ASSERT_EQ(scene.cameras.size(), 2u);
    const Camera& cam = scene.cameras[0];
    EXPECT_EQ(cam.name, "cam");
    EXPECT_EQ(cam.projection, Camera::Projection::Perspective);
    expectNear(cam.eye, {1, 12, 8});
    expectNear(normalize(cam.target - cam.eye), {0, 0, -1});
    expectNear(cam.up, {0, 1, 0});
    EXPECT_NEAR(cam.fovYDeg, degrees(0.8f), 1e-4f);
    EXPECT_FLOAT_EQ(cam.zNear, 0.1f);
    // No zfar: 1000 × the size of the geometry, whose world bounds span (0, 2, 2).
    EXPECT_NEAR(cam.zFar, 1000.0f * std::sqrt(8.0f), 0.1f);
    const Camera& ortho = scene.cameras[1];
    EXPECT_EQ(ortho.projection, Camera::Projection::Orthographic);
    EXPECT_FLOAT_EQ(ortho.orthoHeight, 3.0f);  // 2 · ymag
    EXPECT_FLOAT_EQ(ortho.zNear, 0.01f);
    EXPECT_FLOAT_EQ(ortho.zFar, 50.0f);
}

TEST(GltfLoader, MeshFileSceneUsesTheFilesCamerasAndLights) {
    const LoadedScene loaded = loadScene(test::testDataPath("io/lights.gltf"));
    EXPECT_EQ(loaded.scene.name, "lights");
    EXPECT_EQ(loaded.scene.cameras.size(), 2u);
    EXPECT_EQ(loaded.scene.lights.size(), 4u);  // no headlight added
    EXPECT_EQ(loaded.scene.activeCamera, 0);
}

TEST(GltfLoader, GlbLoadsLikeItsGltfTwin) {
    TestGltf g = TestGltf::triangle();
    g.doc["extensions"]["KHR_lights_punctual"]["lights"] =
        Json::parse(R"([{"type": "point", "intensity": 2}])");
    g.doc["nodes"][0]["extensions"]["KHR_lights_punctual"]["light"] = 0;
    g.doc["nodes"][0]["translation"] = {1, 2, 3};
    const std::string glbPath = writeFile("triangle.glb", g.glb());
    const std::string gltfPath = writeFile("triangle.gltf", g.gltf());
    Scene a, b;
    loadGltfInto(a, glbPath, Mat4f::identity());
    loadGltfInto(b, gltfPath, Mat4f::identity());
    ASSERT_EQ(a.meshes.size(), 1u);
    ASSERT_EQ(b.meshes.size(), 1u);
    EXPECT_EQ(a.meshes[0].positions, b.meshes[0].positions);
    EXPECT_EQ(a.meshes[0].indices, b.meshes[0].indices);
    EXPECT_EQ(a.meshes[0].positions[1], Vec3f(1, 0, 0));
    // No NORMAL attribute: computed from the winding.
    ASSERT_EQ(a.meshes[0].normals.size(), 3u);
    expectNear(a.meshes[0].normals[0], {0, 0, 1});
    ASSERT_EQ(a.lights.size(), 1u);
    expectNear(std::get<PointLight>(a.lights[0].shape).position, {1, 2, 3});
    EXPECT_EQ(a.objects[0].worldFromObject, b.objects[0].worldFromObject);
    // The extension does not decide the format: a GLB named .gltf loads too.
    Scene c;
    loadGltfInto(c, writeFile("glb-named.gltf", g.glb()), Mat4f::identity());
    EXPECT_EQ(c.meshes.size(), 1u);
}

TEST(GltfLoader, MissingAndMalformedFilesAreErrors) {
    EXPECT_THAT(errorOf([] {
                    Scene s;
                    loadGltfInto(s, test::testOutputPath("io_gltf/nothere.gltf"),
                                 Mat4f::identity());
                }),
                HasSubstr("nothere.gltf: file not found"));
    const std::string good = readFile(test::testDataPath("io/lights.gltf"));
    ASSERT_GT(good.size(), 1000u);
    std::string msg = loadError("cut.gltf", good.substr(0, good.size() / 2));
    EXPECT_THAT(msg, HasSubstr("cut.gltf:"));
    EXPECT_THAT(msg, HasSubstr("invalid JSON"));
    EXPECT_THAT(msg, HasSubstr("unexpected end of input"));
    msg = loadError("syntax.gltf", "{\n  \"asset\": {\"version\": \"2.0\"},\n  oops\n}");
    EXPECT_THAT(msg, HasSubstr("syntax.gltf:3:3: invalid JSON"));
    EXPECT_THAT(loadError("overflow.gltf", R"({"asset": {"version": "2.0"}, "x": 1e999})"),
                HasSubstr("overflow.gltf: invalid JSON: number overflow"));
    EXPECT_THAT(loadError("array.gltf", "[1, 2]"), HasSubstr("array.gltf: the JSON document is "
                                                             "not an object"));
    EXPECT_THAT(loadError("empty.gltf", ""), HasSubstr("empty.gltf: the file is empty"));
    EXPECT_THAT(loadError("noasset.gltf", "{}"),
                HasSubstr("noasset.gltf: has no `asset` object, expected one with a version"));
    EXPECT_THAT(loadError("deep.gltf", std::string(100000, '[') + std::string(100000, ']')),
                HasSubstr("deep.gltf:1:129: JSON nested deeper than 128 levels"));
    msg = loadError("version.gltf", R"({"asset": {"version": "1.0"}})");
    EXPECT_THAT(msg, HasSubstr("version.gltf: asset.version is '1.0', expected glTF 2.x"));
    TestGltf g = TestGltf::triangle();
    g.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    EXPECT_THAT(loadError("draco.gltf", g.gltf()),
                HasSubstr("draco.gltf: requires the glTF extension 'KHR_draco_mesh_compression'"));
    g = TestGltf::triangle();
    std::string text = g.gltf();
    text.replace(text.find("base64,") + 7, 4, "!!!!");
    EXPECT_THAT(loadError("base64.gltf", text), HasSubstr("base64.gltf:"));
}

TEST(GltfLoader, TruncatedGlbIsAnError) {
    const std::string glb = TestGltf::triangle().glb();
    for (size_t size : {size_t(5), size_t(11), size_t(16), size_t(30), glb.size() / 2,
                        glb.size() - 8, glb.size() - 1}) {
        SCOPED_TRACE(size);
        const std::string msg = loadError("cut.glb", glb.substr(0, size));
        EXPECT_THAT(msg, HasSubstr("cut.glb: "));
        EXPECT_THAT(msg, HasSubstr("truncated GLB"));
    }
    std::string badChunk = glb;
    uint32_t huge = 0xFFFFFF00u;
    std::memcpy(&badChunk[12], &huge, 4);  // the JSON chunk claims 4 GiB
    EXPECT_THAT(loadError("chunk.glb", badChunk), HasSubstr("chunk.glb: truncated GLB: chunk 0"));
    std::string badMagic = glb;
    badMagic[0] = 'x';
    EXPECT_THAT(loadError("magic.glb", badMagic), HasSubstr("magic.glb: not a GLB file"));
    std::string badVersion = glb;
    badVersion[4] = 1;
    EXPECT_THAT(loadError("version.glb", badVersion), HasSubstr("GLB container version 1"));
}

TEST(GltfLoader, OutOfRangeReferencesAreErrors) {
    auto variant = [](auto edit) {
        TestGltf g = TestGltf::triangle();
        edit(g.doc);
        return g.gltf();
    };
    std::string msg = loadError("accessor.gltf", variant([](Json& d) {
                                    d["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7;
                                }));
    EXPECT_THAT(msg, HasSubstr("accessor.gltf: meshes[0] ('m') primitive 0 POSITION: accessor 7 "
                               "does not exist (the file has 2)"));
    msg = loadError("view.gltf", variant([](Json& d) { d["accessors"][0]["bufferView"] = 9; }));
    EXPECT_THAT(msg, HasSubstr("view.gltf: meshes[0] ('m') primitive 0 POSITION: "
                               "accessors[0].bufferView: bufferView 9 does not exist"));
    msg = loadError("count.gltf", variant([](Json& d) { d["accessors"][0]["count"] = 1000; }));
    EXPECT_THAT(msg, HasSubstr("count.gltf:"));
    EXPECT_THAT(msg, HasSubstr("1000 elements at offset 0 need 12000 bytes, bufferViews[0] has "
                               "36"));
    msg = loadError("offset.gltf", variant([](Json& d) { d["accessors"][1]["byteOffset"] = 4; }));
    EXPECT_THAT(msg, HasSubstr("offset.gltf: meshes[0] ('m') primitive 0 indices: "
                               "accessors[1].count: 3 elements at offset 4 need 10 bytes, "
                               "bufferViews[1] has 6"));
    msg = loadError("buffer.gltf",
                    variant([](Json& d) { d["bufferViews"][1]["byteLength"] = 4000; }));
    EXPECT_THAT(msg, HasSubstr("buffer.gltf: bufferViews[1] (bytes 36 to 4036) runs past the end "
                               "of buffer 0 (44 bytes)"));
    msg = loadError("stride.gltf", variant([](Json& d) { d["bufferViews"][0]["byteStride"] = 4; }));
    EXPECT_THAT(msg, HasSubstr("byteStride 4 is smaller than an element (12 bytes)"));
    msg = loadError("type.gltf", variant([](Json& d) { d["accessors"][0]["type"] = "VEC2"; }));
    EXPECT_THAT(msg, HasSubstr("type.gltf: meshes[0] ('m') primitive 0 POSITION (accessors[0]): "
                               "has type 2, expected VEC3"));
    msg = loadError("node.gltf", variant([](Json& d) { d["nodes"][0]["children"] = {5}; }));
    EXPECT_THAT(msg, HasSubstr("node.gltf: nodes[0] has child 5, the file has 1 nodes"));
    msg = loadError("cycle.gltf", variant([](Json& d) { d["nodes"][0]["children"] = {0}; }));
    EXPECT_THAT(msg, HasSubstr("cycle.gltf: nodes[0] is reached twice"));
    msg = loadError("mesh.gltf", variant([](Json& d) { d["nodes"][0]["mesh"] = 3; }));
    EXPECT_THAT(msg, HasSubstr("mesh.gltf: nodes[0] has mesh 3, the file has 1 meshes"));
    msg = loadError("material.gltf",
                    variant([](Json& d) { d["meshes"][0]["primitives"][0]["material"] = 2; }));
    EXPECT_THAT(msg, HasSubstr("material.gltf: meshes[0] ('m') primitive 0: material 2 does not "
                               "exist"));
    msg = loadError("light.gltf", variant([](Json& d) {
                        d["nodes"][0]["extensions"]["KHR_lights_punctual"]["light"] = 4;
                    }));
    EXPECT_THAT(msg, HasSubstr("light.gltf: nodes[0] refers to light 4, the file has 0"));
    msg = loadError("matrix.gltf", variant([](Json& d) { d["nodes"][0]["matrix"] = {1, 0, 0}; }));
    EXPECT_THAT(
        msg,
        HasSubstr("matrix.gltf: nodes[0].matrix: has 3 elements, expected an array of 16 numbers"));
    msg = loadError("scene.gltf", variant([](Json& d) { d["scene"] = 4; }));
    EXPECT_THAT(msg, HasSubstr("scene.gltf:"));
    msg = loadError(
        "spot.gltf", variant([](Json& d) {
            d["extensions"]["KHR_lights_punctual"]["lights"] = Json::parse(
                R"([{"type": "spot", "spot": {"innerConeAngle": 1, "outerConeAngle": 0.5}}])");
            d["nodes"][0]["extensions"]["KHR_lights_punctual"]["light"] = 0;
        }));
    EXPECT_THAT(msg, HasSubstr("spot.gltf: KHR_lights_punctual lights[0]: spot cone inner 1 and "
                               "outer 0.5 radians"));
}

TEST(GltfLoader, BadIndicesAndValuesAreErrors) {
    std::string msg = loadError("index.gltf", TestGltf::triangle(1.0f, 7).gltf());
    EXPECT_THAT(msg, HasSubstr("index.gltf: meshes[0] ('m') primitive 0: index 7 (element 2 of "
                               "the indices) is out of range, the primitive has 3 vertices"));
    msg = loadError("index.glb", TestGltf::triangle(1.0f, 7).glb());
    EXPECT_THAT(msg, HasSubstr("index.glb: meshes[0] ('m') primitive 0: index 7"));
    msg = loadError("nan.gltf", TestGltf::triangle(std::numeric_limits<float>::quiet_NaN()).gltf());
    EXPECT_THAT(msg, HasSubstr("nan.gltf: meshes[0] ('m') primitive 0: POSITION 1 is (nan, 0, 0), "
                               "expected finite numbers"));
    msg = loadError("inf.glb", TestGltf::triangle(std::numeric_limits<float>::infinity()).glb());
    EXPECT_THAT(msg, HasSubstr("inf.glb: meshes[0] ('m') primitive 0: POSITION 1 is (inf"));
    TestGltf g = TestGltf::triangle();
    g.doc["accessors"][1]["count"] = 2;
    g.doc["bufferViews"][1]["byteLength"] = 4;
    EXPECT_THAT(loadError("two.gltf", g.gltf()),
                HasSubstr("two.gltf: meshes[0] ('m') primitive 0: 2 indices, expected a multiple "
                          "of 3"));
}

TEST(GltfLoader, NonTriangleModesAreSkippedWithAWarning) {
    TestGltf g = TestGltf::triangle();
    g.doc["meshes"][0]["primitives"][0]["mode"] = 3;  // LINE_STRIP
    const std::string path = writeFile("linestrip.gltf", g.gltf());
    Scene scene;
    std::vector<std::string> warnings;
    EXPECT_TRUE(loadGltfInto(scene, path, Mat4f::identity(), &warnings).empty());
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_THAT(warnings[0], HasSubstr("linestrip.gltf: meshes[0] ('m') primitive 0: mode 3 "
                                       "(LINE_STRIP) draws no triangles, skipped"));
    // As a whole scene there is then nothing to render.
    EXPECT_THAT(errorOf([&] { loadMeshFileScene(path); }),
                HasSubstr("linestrip.gltf: contains no triangles"));
}

// The thin lens of the ray-traced methods rides in a camera's extras.
TEST(GltfLoader, CameraExtrasCarryTheThinLens) {
    TestGltf g = TestGltf::triangle();
    g.doc["nodes"].push_back({{"camera", 0}, {"translation", {0, 0, 3}}});
    g.doc["scenes"][0]["nodes"].push_back(1);
    g.doc["cameras"] = Json::array({{{"type", "perspective"},
                                     {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}},
                                     {"extras", {{"aperture", 0.2}, {"focus_distance", 2.5}}}}});
    Scene scene;
    loadGltfInto(scene, writeFile("lens.gltf", g.gltf()), Mat4f::identity());
    ASSERT_EQ(scene.cameras.size(), 1u);
    EXPECT_FLOAT_EQ(scene.cameras[0].aperture, 0.2f);
    EXPECT_FLOAT_EQ(scene.cameras[0].focusDistance, 2.5f);
    g.doc["cameras"][0]["extras"]["aperture"] = -1;
    EXPECT_THAT(loadError("bad-lens.gltf", g.gltf()),
                HasSubstr("extras.aperture: expected a number >= 0"));
}

}  // namespace
}  // namespace lucerna
