// OBJ/MTL (src/io/obj_loader.cpp): two materials give two meshes, every MTL field maps onto the
// Material, vertices weld by their index triple, and hostile files fail with an Error naming the
// file and line (never a crash or a hang).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.h"
#include "io/scene_loader.h"
#include "support/golden.h"
#include "support/test_util.h"

namespace lucerna {
namespace {

using ::testing::HasSubstr;

using test::errorOf;

// Writes `bytes` to the test output folder and returns the path.
std::string writeFile(const std::string& name, const std::string& bytes) {
    return test::writeTestFile("io_obj/" + name, bytes);
}

std::string loadError(const std::string& name, const std::string& text) {
    const std::string path = writeFile(name, text);
    return errorOf([&] {
        Scene scene;
        loadObjInto(scene, path, Mat4f::identity());
    });
}

void expectNear(Vec3f actual, Vec3f expected, float tolerance = 1e-6f) {
    EXPECT_NEAR(actual.x, expected.x, tolerance);
    EXPECT_NEAR(actual.y, expected.y, tolerance);
    EXPECT_NEAR(actual.z, expected.z, tolerance);
}

TEST(ObjLoader, TwoMaterialsGiveTwoWeldedMeshes) {
    Scene scene;
    std::vector<std::string> warnings;
    const Mat4f worldFromFile = translate({10, 0, 0});
    const std::vector<int> objects = loadObjInto(
        scene, test::testDataPath("io/obj/two_materials.obj"), worldFromFile, &warnings);
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    ASSERT_EQ(objects.size(), 2u);
    ASSERT_EQ(scene.meshes.size(), 2u);
    ASSERT_EQ(scene.materials.size(), 2u);

    // The quad: four corners welded from the triple (v, vt, vn), triangulated into two.
    const Object& quad = scene.objects[size_t(objects[0])];
    EXPECT_EQ(quad.name, "two_materials/red");
    EXPECT_EQ(quad.worldFromObject, worldFromFile);
    const Mesh& quadMesh = scene.meshes[size_t(quad.mesh)];
    EXPECT_EQ(quadMesh.vertexCount(), 4u);
    EXPECT_EQ(quadMesh.triangleCount(), 2u);
    ASSERT_EQ(quadMesh.normals.size(), 4u);
    expectNear(quadMesh.normals[0], {0, 0, 1});
    ASSERT_EQ(quadMesh.uvs.size(), 4u);
    for (size_t i = 0; i < 4; ++i)  // kept as in the file (lower-left origin): uv = xy here
        EXPECT_EQ(quadMesh.uvs[i], Vec2f(quadMesh.positions[i].x, quadMesh.positions[i].y));

    // The triangle from relative indices: v1, v2, v5 with vt1, vt2, vt4.
    const Object& tri = scene.objects[size_t(objects[1])];
    const Mesh& triMesh = scene.meshes[size_t(tri.mesh)];
    ASSERT_EQ(triMesh.vertexCount(), 3u);
    EXPECT_EQ(triMesh.triangleCount(), 1u);
    EXPECT_EQ(triMesh.positions[0], Vec3f(0, 0, 0));
    EXPECT_EQ(triMesh.positions[1], Vec3f(1, 0, 0));
    EXPECT_EQ(triMesh.positions[2], Vec3f(0.5f, 0.5f, 1));
    EXPECT_EQ(triMesh.uvs[2], Vec2f(0, 1));

    // Every MTL field.
    const Material& red = scene.materials[size_t(quad.material)];
    EXPECT_EQ(red.name, "red");
    expectNear(red.ambient, {0.1f, 0, 0});
    expectNear(red.diffuse, {0.8f, 0.1f, 0.1f});
    expectNear(red.specular, {0.5f, 0.5f, 0.5f});
    EXPECT_FLOAT_EQ(red.shininess, 64);
    EXPECT_FLOAT_EQ(red.opacity, 1);
    EXPECT_FLOAT_EQ(red.reflectivity, 0);  // illum 2
    ASSERT_TRUE(red.diffuseMap.present());
    EXPECT_EQ(red.diffuseMap.scale, Vec2f(2, 3));          // -s 2 3 1
    EXPECT_EQ(red.diffuseMap.offset, Vec2f(0.25f, 0.5f));  // -o 0.25 0.5 0
    EXPECT_EQ(red.diffuseMap.wrap, TextureWrap::Repeat);
    const Material& glass = scene.materials[size_t(tri.material)];
    EXPECT_EQ(glass.name, "glass");
    expectNear(glass.emission, {0.05f, 0.1f, 0.15f});
    EXPECT_FLOAT_EQ(glass.shininess, 200);
    EXPECT_NEAR(glass.opacity, 0.75f, 1e-6f);  // Tr 0.25
    EXPECT_FLOAT_EQ(glass.ior, 1.5f);
    EXPECT_FLOAT_EQ(glass.reflectivity, 0.9f);  // illum 4: max(Ks)
    ASSERT_TRUE(glass.specularMap.present() && glass.emissionMap.present());
    EXPECT_EQ(glass.specularMap.wrap, TextureWrap::Clamp);  // -clamp on

    // Texture paths are relative to the MTL's folder; one file, two encodings.
    ASSERT_EQ(scene.textures.size(), 2u);
    EXPECT_EQ(glass.emissionMap.texture, red.diffuseMap.texture);
    EXPECT_TRUE(scene.textures[size_t(red.diffuseMap.texture)].srgb);
    EXPECT_FALSE(scene.textures[size_t(glass.specularMap.texture)].srgb);
    EXPECT_THAT(scene.textures[0].path, HasSubstr("io/checker2x2.png"));
    EXPECT_EQ(scene.textures[0].image.width(), 2);
}

TEST(ObjLoader, MissingNormalsAreComputedAndMissingMtlIsAWarning) {
    const std::string path = writeFile("no_normals.obj",
                                       "mtllib nothere.mtl\nusemtl shiny\n"
                                       "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    Scene scene;
    std::vector<std::string> warnings;
    loadObjInto(scene, path, Mat4f::identity(), &warnings);
    ASSERT_EQ(scene.meshes.size(), 1u);
    ASSERT_EQ(scene.meshes[0].normals.size(), 3u);
    expectNear(scene.meshes[0].normals[0], {0, 0, 1});
    EXPECT_TRUE(scene.meshes[0].uvs.empty());
    ASSERT_EQ(scene.materials.size(), 1u);
    EXPECT_EQ(scene.materials[0].diffuse, Material{}.diffuse);
    ASSERT_FALSE(warnings.empty());
    EXPECT_THAT(warnings[0], HasSubstr("material library 'nothere.mtl' (resolved to "));
    EXPECT_THAT(warnings[0], HasSubstr("no_normals.obj"));
}

TEST(ObjLoader, MeshFileSceneAddsCameraAndHeadlight) {
    const LoadedScene loaded = loadScene(test::testDataPath("io/obj/two_materials.obj"));
    const Scene& s = loaded.scene;
    EXPECT_EQ(s.name, "two_materials");
    ASSERT_EQ(s.cameras.size(), 1u);
    ASSERT_EQ(s.lights.size(), 1u);
    ASSERT_TRUE(std::holds_alternative<DirectionalLight>(s.lights[0].shape));
    EXPECT_EQ(s.lights[0].diffuse, Vec3f{1.0f});
    // The camera looks at the centre of the bounds and sees all of it: every corner of the
    // bounds is in front of it and inside its near/far range.
    const Bounds3f b = s.bounds();
    const Camera& c = s.cameras[0];
    expectNear(c.target, b.center());
    const Mat4f view = c.viewFromWorld();
    for (int i = 0; i < 8; ++i) {
        const float depth = -view.point(b.corner(i)).z;
        EXPECT_GT(depth, c.zNear);
        EXPECT_LT(depth, c.zFar);
    }
    // The light comes from behind the camera (it travels roughly along the view direction).
    EXPECT_GT(
        dot(std::get<DirectionalLight>(s.lights[0].shape).direction, normalize(c.target - c.eye)),
        0.5f);
}

TEST(ObjLoader, OutOfRangeIndicesNameTheLine) {
    std::string msg = loadError("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 999\n");
    EXPECT_THAT(msg, HasSubstr("range.obj:4: face vertex '999': vertex index 999 is out of "
                               "range, the file has 3 vertices"));
    msg = loadError("relative.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n");
    EXPECT_THAT(msg, HasSubstr("relative.obj:3: face vertex '-3': relative vertex index -3 "
                               "reaches before the first vertex (2 defined so far)"));
    msg = loadError("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    EXPECT_THAT(msg, HasSubstr("zero.obj:4: face vertex '0': vertex index '0' is not a non-zero "
                               "integer"));
    msg = loadError("uv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n");
    EXPECT_THAT(msg, HasSubstr("uv.obj:5: face vertex '2/2': texture coordinate index 2 is out "
                               "of range, the file has 1 texture coordinate"));
    msg = loadError("normal.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n");
    EXPECT_THAT(msg, HasSubstr("normal.obj:4: face vertex '1//1': normal index 1 is out of "
                               "range, the file has 0 normals"));
    msg = loadError("huge.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n");
    EXPECT_THAT(msg, HasSubstr("huge.obj:4:"));
    msg = loadError("junk.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n");
    EXPECT_THAT(msg, HasSubstr("junk.obj:4: face vertex 'x'"));
}

TEST(ObjLoader, BadNumbersAndTruncatedLinesNameTheLine) {
    std::string msg = loadError("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_THAT(msg, HasSubstr("nan.obj:1: 'v' coordinate 1 is 'nan', expected a finite number"));
    msg = loadError("inf.obj", "v 0 0 0\nv 1 1e999 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_THAT(msg, HasSubstr("inf.obj:2: 'v' coordinate 2 is '1e999'"));
    msg = loadError("short.obj", "v 0 0 0\nv 1 0\n");
    EXPECT_THAT(msg, HasSubstr("short.obj:2: 'v' needs 3 coordinates, got 2"));
    // Each test's files have names of their own: ctest runs the tests in parallel.
    msg = loadError("nan_normal.obj", "vn 0 0 nan\n");
    EXPECT_THAT(msg, HasSubstr("nan_normal.obj:1: 'vn' coordinate 3 is 'nan'"));
    msg = loadError("text.obj", "v 0 zero 0\n");
    EXPECT_THAT(msg, HasSubstr("text.obj:1: 'v' coordinate 2 is 'zero', expected a number"));
    msg = loadError("face.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n");
    EXPECT_THAT(msg, HasSubstr("face.obj:3: face has 2 vertices, expected at least 3"));
    std::string big;
    for (int i = 0; i < 300; ++i) big.append("v ").append(std::to_string(i)).append(" 0 0\n");
    big += "f";
    for (int i = 1; i <= 300; ++i) big.append(" ").append(std::to_string(i));
    msg = loadError("big.obj", big + "\n");
    EXPECT_THAT(msg, HasSubstr("big.obj:301: face has 300 vertices, more than the 255 accepted"));
    // A file cut in the middle of a line.
    msg = loadError("cut.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nv 0.5 0.");
    EXPECT_THAT(msg, HasSubstr("cut.obj:5: 'v' needs 3 coordinates, got 2"));
}

TEST(ObjLoader, EmptyAndBinaryFilesAreErrors) {
    EXPECT_THAT(loadError("empty.obj", ""), HasSubstr("empty.obj: the file is empty"));
    EXPECT_THAT(loadError("blank.obj", "\n\n  \n"), HasSubstr("blank.obj: the file is empty"));
    EXPECT_THAT(loadError("nofaces.obj", "# only vertices\nv 0 0 0\nv 1 0 0\n"),
                HasSubstr("nofaces.obj: contains no faces"));
    std::string garbage;
    for (int i = 0; i < 4096; ++i) garbage += char((i * 7919 + 13) % 256);
    EXPECT_THAT(loadError("garbage.obj", garbage), HasSubstr("garbage.obj: byte"));
    // High bytes without NUL: nothing tinyobjloader would read as geometry.
    std::string noNul;
    for (int i = 0; i < 4096; ++i) noNul += char(0x80 + (i * 31) % 120);
    EXPECT_THAT(loadError("high.obj", noNul), HasSubstr("high.obj: contains no faces"));
    EXPECT_THAT(errorOf([] {
                    Scene s;
                    loadObjInto(s, test::testOutputPath("io_obj/does-not-exist.obj"),
                                Mat4f::identity());
                }),
                HasSubstr("does-not-exist.obj: file not found"));
}

TEST(ObjLoader, LinesPointsAndTagsAreIgnoredNotFatal) {
    const std::string path = writeFile("mixed.obj",
                                       "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0 # a comment\n"
                                       "l 1 2\np 3\nt crease 2/0/0 1 2\nf 1 2 3 # comment\n");
    Scene scene;
    std::vector<std::string> warnings;
    loadObjInto(scene, path, Mat4f::identity(), &warnings);
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_EQ(scene.meshes[0].triangleCount(), 1u);
    EXPECT_EQ(scene.meshes[0].positions[0], Vec3f(0, 0, 0));  // the BOM did not eat the v
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_THAT(warnings[0], HasSubstr("ignored 2 line/point elements"));
}

TEST(ObjLoader, PolygonsAreTriangulated) {
    const std::string path = writeFile("hexagon.obj",
                                       "v 1 0 0\nv 0.5 0.87 0\nv -0.5 0.87 0\nv -1 0 0\n"
                                       "v -0.5 -0.87 0\nv 0.5 -0.87 0\nf 1 2 3 4 5 6\n");
    Scene scene;
    loadObjInto(scene, path, Mat4f::identity());
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_EQ(scene.meshes[0].triangleCount(), 4u);
    EXPECT_EQ(scene.meshes[0].vertexCount(), 6u);
}

// Sum of the areas of a mesh's triangles.
double meshArea(const Mesh& m) {
    double area = 0;
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const Vec3f a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]],
                    c = m.positions[m.indices[t + 2]];
        area += double(length(cross(b - a, c - a))) / 2;
    }
    return area;
}

// Whether any triangle of the mesh (in the z = 0 plane) covers the point (x, y).
bool covers(const Mesh& m, float x, float y) {
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const Vec3f a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]],
                    c = m.positions[m.indices[t + 2]];
        auto edge = [&](Vec3f p, Vec3f q) {
            return (q.x - p.x) * (y - p.y) - (q.y - p.y) * (x - p.x);
        };
        const float e0 = edge(a, b), e1 = edge(b, c), e2 = edge(c, a);
        if ((e0 >= 0 && e1 >= 0 && e2 >= 0) || (e0 <= 0 && e1 <= 0 && e2 <= 0)) return true;
    }
    return false;
}

TEST(ObjLoader, RingsDrawnAsOneLoopKeepTheirHole) {
    // A ring as exporters write it: `segments` outer and inner vertices, one face that walks
    // the outer circle, crosses a bridge, walks the inner circle backwards and returns: the
    // bridge's end points appear twice, 2 · (segments + 1) corners in all.
    for (int segments : {32, 16}) {
        SCOPED_TRACE(segments);
        std::string obj;
        const double kPi = 3.14159265358979323846;
        for (float r : {2.0f, 1.0f})
            for (int i = 0; i < segments; ++i)
                obj += fmt::format("v {} {} 0\n", r * std::cos(2 * kPi * i / segments),
                                   r * std::sin(2 * kPi * i / segments));
        obj += "f";
        for (int i = 0; i <= segments; ++i) obj += fmt::format(" {}", 1 + i % segments);
        for (int i = segments; i >= 0; --i) obj += fmt::format(" {}", 1 + segments + i % segments);
        obj += "\n";
        const std::string path = writeFile(fmt::format("ring{}.obj", segments), obj);
        Scene scene;
        std::vector<std::string> warnings;
        loadObjInto(scene, path, Mat4f::identity(), &warnings);
        EXPECT_TRUE(warnings.empty()) << warnings.front();
        ASSERT_EQ(scene.meshes.size(), 1u);
        const Mesh& m = scene.meshes[0];
        EXPECT_EQ(m.triangleCount(), size_t(2 * segments));  // n − 2 of 2·segments + 2 corners
        // The polygon's area: the outer polygon's less the inner one's.
        const double polygon = 0.5 * segments * std::sin(2 * kPi / segments) * (4 - 1);
        EXPECT_NEAR(meshArea(m), polygon, 1e-4 * polygon);
        EXPECT_FALSE(covers(m, 0, 0)) << "a triangle covers the hole";
        EXPECT_FALSE(covers(m, 0.5f, 0.3f)) << "a triangle covers the hole";
    }
}

TEST(ObjLoader, KeyholesAndStarsGiveNMinusTwoTriangles) {
    // A 4×4 square with a 2×2 hole joined by a bridge from (0, 0) to (1, 1), and a star.
    const std::string keyhole = writeFile("keyhole.obj",
                                          "v 0 0 0\nv 4 0 0\nv 4 4 0\nv 0 4 0\n"
                                          "v 1 1 0\nv 1 3 0\nv 3 3 0\nv 3 1 0\n"
                                          "f 1 2 3 4 1 5 6 7 8 5\n");
    Scene scene;
    std::vector<std::string> warnings;
    loadObjInto(scene, keyhole, Mat4f::identity(), &warnings);
    EXPECT_TRUE(warnings.empty());
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_EQ(scene.meshes[0].triangleCount(), 8u);
    EXPECT_NEAR(meshArea(scene.meshes[0]), 12, 1e-5);
    EXPECT_FALSE(covers(scene.meshes[0], 2, 2));

    std::string star;
    for (int i = 0; i < 24; ++i) {
        const double a = 3.14159265358979323846 * i / 12, r = i % 2 == 0 ? 3.0 : 0.5;
        star += fmt::format("v {} {} 0\n", r * std::cos(a), r * std::sin(a));
    }
    star += "f";
    for (int i = 1; i <= 24; ++i) star += fmt::format(" {}", i);
    Scene starScene;
    loadObjInto(starScene, writeFile("star.obj", star + "\n"), Mat4f::identity());
    ASSERT_EQ(starScene.meshes.size(), 1u);
    EXPECT_EQ(starScene.meshes[0].triangleCount(), 22u);
    EXPECT_NEAR(meshArea(starScene.meshes[0]), 12 * 3 * 0.5 * std::sin(3.14159265358979 / 12),
                1e-4);
}

TEST(ObjLoader, ADegenerateFaceIsAWarningNamingItsLine) {
    // A quad with a repeated corner has one triangle, not two; a face on a line has none.
    const std::string path = writeFile("degenerate.obj",
                                       "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\n"
                                       "f 1 2 3\nf 1 2 2 3\nf 1 2 4 2\n");
    Scene scene;
    std::vector<std::string> warnings;
    loadObjInto(scene, path, Mat4f::identity(), &warnings);
    ASSERT_EQ(warnings.size(), 2u);
    EXPECT_THAT(warnings[0], HasSubstr("degenerate.obj:6: the 4-vertex face gives 1 triangle "
                                       "instead of 2"));
    EXPECT_THAT(warnings[1], HasSubstr("degenerate.obj:7: the 4-vertex face gives 0 triangles"));
}

TEST(ObjLoader, HugeTrianglesGetValidNormals) {
    const std::string path =
        writeFile("huge_triangle.obj", "v -1e30 -1e30 0\nv 1e30 -1e30 0\nv 0 1e30 0\nf 1 2 3\n");
    Scene scene;
    loadObjInto(scene, path, Mat4f::identity());
    ASSERT_EQ(scene.meshes.size(), 1u);
    for (const Vec3f& n : scene.meshes[0].normals) expectNear(n, {0, 0, 1});
}

TEST(ObjLoader, MaterialNamesWithSpacesAndWindowsTexturePaths) {
    // `newmtl` / `usemtl` names with spaces, and a texture path with backslashes after options.
    std::ifstream png(test::testDataPath("io/checker2x2.png"), std::ios::binary);
    std::ostringstream bytes;
    bytes << png.rdbuf();
    const std::string checker = bytes.str();
    test::writeTestFile("io_obj/win/tex/checker.png", checker);
    writeFile("win/spaces.mtl",
              "newmtl My Red Material  \nKd 1 0 0\nmap_Kd -s 2 2 1 .\\tex\\checker.png\n"
              "newmtl My Blue Material\nKd 0 0 1\n");
    const std::string path = writeFile("win/spaces.obj",
                                       "mtllib spaces.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                       "usemtl   My Red Material \nf 1 2 3\n"
                                       "usemtl My Blue Material\nf 2 4 3\n");
    Scene scene;
    std::vector<std::string> warnings;
    const std::vector<int> objects = loadObjInto(scene, path, Mat4f::identity(), &warnings);
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    ASSERT_EQ(objects.size(), 2u);
    const Material& red = scene.materials[size_t(scene.objects[size_t(objects[0])].material)];
    const Material& blue = scene.materials[size_t(scene.objects[size_t(objects[1])].material)];
    EXPECT_EQ(red.name, "My Red Material");
    EXPECT_EQ(red.diffuse, Color3f(1, 0, 0));
    ASSERT_TRUE(red.diffuseMap.present());
    EXPECT_EQ(red.diffuseMap.scale, Vec2f(2, 2));
    EXPECT_EQ(scene.textures[size_t(red.diffuseMap.texture)].image.width(), 2);
    EXPECT_EQ(blue.name, "My Blue Material");
    EXPECT_EQ(blue.diffuse, Color3f(0, 0, 1));
}

}  // namespace
}  // namespace lucerna
