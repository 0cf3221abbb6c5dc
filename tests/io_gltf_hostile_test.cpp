// glTF and GLB files built to attack the loader (src/io/gltf_loader.cpp, gltf_container.cpp):
// accessor, index, sparse and image offsets near 2^64 or negative, external buffers that are
// FIFOs, folders or devices, schema violations tinygltf would accept, and the primitive modes.
// Each must give an Error naming the file and the JSON path (or a warning), never a crash, a
// hang or bytes from outside the buffer.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/stat.h>

#include <fcntl.h>
#include <unistd.h>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <future>
#include <string>

#include "core/error.h"
#include "io/gltf_container.h"
#include "io/scene_loader.h"
#include "support/test_gltf.h"
#include "support/test_util.h"

namespace lucerna {
namespace {

using ::testing::HasSubstr;
using Json = nlohmann::json;
using test::errorOf;
using test::TestGltf;

std::string writeFile(const std::string& name, const std::string& bytes) {
    return test::writeTestFile("io_gltf/" + name, bytes);
}

std::string loadError(const std::string& name, const std::string& bytes) {
    const std::string path = writeFile(name, bytes);
    return errorOf([&] {
        Scene scene;
        loadGltfInto(scene, path, Mat4f::identity());
    });
}

// byteOffset 2^64 − 4 on three VEC3 floats: the unchecked sum wraps to 32 bytes, which fit the
// 36-byte view, and the first coordinate would be read from the 4 bytes before the buffer.
TEST(GltfHostile, AccessorByteOffsetNear2To64IsRefused) {
    TestGltf g = TestGltf::triangle();
    g.doc["accessors"][0]["byteOffset"] = UINT64_MAX - 3;
    const std::string msg = loadError("offset-wrap.gltf", g.gltf());
    EXPECT_THAT(msg, HasSubstr("offset-wrap.gltf: "));
    EXPECT_THAT(msg, HasSubstr("accessors[0].byteOffset"));
    EXPECT_THAT(msg, HasSubstr("18446744073709551612"));
}

// A stride of 252 over 65536 elements from byteOffset 2^64 − 16,514,832: the sum wraps to
// exactly 0 and the reads start 16 MB before the buffer (SIGSEGV).
TEST(GltfHostile, StridedAccessorWrappingToZeroIsRefused) {
    TestGltf g = TestGltf::triangle();
    g.bin.assign(65536, '\0');
    g.doc["bufferViews"] =
        Json::parse(R"([{"buffer": 0, "byteOffset": 0, "byteLength": 65536, "byteStride": 252}])");
    g.doc["accessors"] = Json::array({{{"bufferView", 0},
                                       {"componentType", 5126},
                                       {"count", 65536},
                                       {"type", "VEC3"},
                                       {"byteOffset", UINT64_MAX - 16514832 + 1}}});
    g.doc["meshes"][0]["primitives"][0].erase("indices");
    const std::string msg = loadError("stride-wrap.gltf", g.gltf());
    EXPECT_THAT(msg, HasSubstr("stride-wrap.gltf: "));
    EXPECT_THAT(msg, HasSubstr("accessors[0].byteOffset"));
}

TEST(GltfHostile, IndexByteOffsetNear2To64IsRefused) {
    TestGltf g = TestGltf::triangle();
    g.doc["accessors"][1]["byteOffset"] = UINT64_MAX - 1;
    const std::string msg = loadError("index-wrap.glb", g.glb());
    EXPECT_THAT(msg, HasSubstr("index-wrap.glb: meshes[0] ('m') primitive 0 indices: "
                               "accessors[1].byteOffset 18446744073709551614 leaves no room for "
                               "an element of 2 bytes in bufferViews[1] (6 bytes)"));
}

TEST(GltfHostile, HugeCountIsRefusedWithoutOverflow) {
    TestGltf g = TestGltf::triangle();
    g.doc["bufferViews"][0]["byteStride"] = 12;
    g.doc["accessors"][0]["count"] = uint64_t(1) << 62;  // × 12 wraps to 0 in 64 bits
    EXPECT_THAT(loadError("count-wrap.gltf", g.gltf()),
                HasSubstr("accessors[0].count: 4611686018427387904 elements at offset 0 need "
                          "55340232221128654848 bytes, bufferViews[0] has 36"));
}

TEST(GltfHostile, NegativeOffsetIsRefusedWithItsPath) {
    TestGltf g = TestGltf::triangle();
    g.doc["accessors"][0]["byteOffset"] = -4;  // tinygltf would read it as 0
    EXPECT_THAT(loadError("negative.gltf", g.gltf()),
                HasSubstr("negative.gltf: accessors[0].byteOffset: expected an index (an integer "
                          ">= 0), got -4"));
}

// The triangle with a sparse accessor that moves vertex 1 to x = 5: indices (uint8) at byte
// 44, values (one VEC3) at byte 48.
TestGltf sparseTriangle() {
    TestGltf g = TestGltf::triangle();
    g.bin.resize(44);
    test::append(g.bin, uint8_t(1));
    g.bin.append(3, '\0');
    for (float v : {5.0f, 0.0f, 0.0f}) test::append(g.bin, v);
    g.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 44}, {"byteLength", 1}});
    g.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 12}});
    g.doc["accessors"][0]["sparse"] = Json::parse(R"({"count": 1,
        "indices": {"bufferView": 2, "componentType": 5121},
        "values": {"bufferView": 3}})");
    return g;
}

TEST(GltfHostile, SparseAccessorIsAppliedAndChecked) {
    Scene scene;
    loadGltfInto(scene, writeFile("sparse.glb", sparseTriangle().glb()), Mat4f::identity());
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_EQ(scene.meshes[0].positions[0], Vec3f(0, 0, 0));
    EXPECT_EQ(scene.meshes[0].positions[1], Vec3f(5, 0, 0));
    EXPECT_EQ(scene.meshes[0].positions[2], Vec3f(0, 1, 0));

    TestGltf g = sparseTriangle();
    g.doc["accessors"][0]["sparse"]["indices"]["byteOffset"] = 2147483647;
    EXPECT_THAT(loadError("sparse-indices.gltf", g.gltf()),
                HasSubstr("accessors[0].sparse.indices.byteOffset 2147483647 leaves no room for an "
                          "element of 1 bytes in bufferViews[2] (1 bytes)"));
    g = sparseTriangle();
    g.doc["accessors"][0]["sparse"]["values"]["byteOffset"] = uint64_t(1) << 40;  // beyond int
    EXPECT_THAT(loadError("sparse-values.gltf", g.gltf()),
                HasSubstr("accessors[0].sparse.values.byteOffset: expected an index (an integer "
                          "in 0..2147483647), got 1099511627776"));
    g = sparseTriangle();
    g.doc["accessors"][0]["sparse"]["values"]["byteOffset"] = 4;
    EXPECT_THAT(loadError("sparse-values2.gltf", g.gltf()),
                HasSubstr("accessors[0].sparse.values.byteOffset 4 leaves no room for an element "
                          "of 12 bytes in bufferViews[3] (12 bytes)"));
    g = sparseTriangle();
    g.bin[44] = 7;
    EXPECT_THAT(loadError("sparse-index.gltf", g.gltf()),
                HasSubstr("accessors[0].sparse.indices: element 0 is 7, the accessor has 3 "
                          "elements"));
    g = sparseTriangle();
    g.doc["accessors"][0]["sparse"]["count"] = 4;
    EXPECT_THAT(loadError("sparse-count.gltf", g.gltf()),
                HasSubstr("accessors[0].sparse.count is 4, expected 1..3"));
}

// A material whose base colour texture is images[0], edited by the test.
TestGltf texturedTriangle(const Json& image) {
    TestGltf g = TestGltf::triangle();
    g.doc["materials"] = Json::parse(R"([{"pbrMetallicRoughness": {"baseColorTexture":
        {"index": 0}}}])");
    g.doc["meshes"][0]["primitives"][0]["material"] = 0;
    g.doc["textures"] = Json::parse(R"([{"source": 0}])");
    g.doc["images"] = Json::array({image});
    return g;
}

std::vector<std::string> loadWarnings(const std::string& path) {
    Scene scene;
    std::vector<std::string> warnings;
    loadGltfInto(scene, path, Mat4f::identity(), &warnings);
    return warnings;
}

TEST(GltfHostile, ImageBufferViewIsChecked) {
    const TestGltf g = texturedTriangle({{"bufferView", 9}, {"mimeType", "image/png"}});
    const auto warnings = loadWarnings(writeFile("image-view.gltf", g.gltf()));
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_THAT(warnings[0], HasSubstr("images[0].bufferView: bufferView 9 does not exist (the "
                                       "file has 2)"));
}

// A fresh folder under the test output.
std::string freshFolder(const std::string& name) {
    const std::string dir = test::testOutputPath("io_gltf/" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

// The triangle with its buffer in the file named by `uri`, written into `dir`.
std::string externalBufferGltf(const std::string& dir, const std::string& uri) {
    TestGltf g = TestGltf::triangle();
    Json d = g.doc;
    d["buffers"] = Json::array({{{"byteLength", g.bin.size()}, {"uri", uri}}});
    return test::writeTestFile(dir.substr(test::testOutputPath("").size()) + "/scene.gltf",
                               d.dump());
}

std::string loadPathError(const std::string& path) {
    return errorOf([&] {
        Scene scene;
        loadGltfInto(scene, path, Mat4f::identity());
    });
}

TEST(GltfHostile, ExternalBufferGoesThroughTheFileReader) {
    const std::string dir = freshFolder("external");
    // A regular file beside the glTF loads, whatever the working folder.
    test::writeTestFile("io_gltf/external/tri.bin", TestGltf::triangle().bin);
    Scene scene;
    loadGltfInto(scene, externalBufferGltf(dir, "tri.bin"), Mat4f::identity());
    EXPECT_EQ(scene.meshes.size(), 1u);

    EXPECT_THAT(loadPathError(externalBufferGltf(dir, "missing.bin")),
                HasSubstr("scene.gltf: buffers[0].uri 'missing.bin': "));
    EXPECT_THAT(loadPathError(externalBufferGltf(dir, "missing.bin")),
                HasSubstr("missing.bin: file not found"));
    std::filesystem::create_directories(dir + "/folder.bin");
    EXPECT_THAT(loadPathError(externalBufferGltf(dir, "folder.bin")),
                HasSubstr("folder.bin: is a directory, expected a file"));
    EXPECT_THAT(loadPathError(externalBufferGltf(dir, "/dev/zero")),
                HasSubstr("buffers[0].uri '/dev/zero': /dev/zero: is not a regular file "
                          "(character device)"));
    // Larger than its byteLength: refused before reading it.
    test::writeTestFile("io_gltf/external/big.bin", std::string(1000, 'x'));
    EXPECT_THAT(loadPathError(externalBufferGltf(dir, "big.bin")),
                HasSubstr("big.bin: file is 1000 bytes, more than the 44 bytes accepted"));
}

TEST(GltfHostile, ExternalBufferFifoDoesNotHang) {
    const std::string dir = freshFolder("fifo");
    const std::string fifo = dir + "/pipe.bin";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const std::string path = externalBufferGltf(dir, "pipe.bin");
    auto loading = std::async(std::launch::async, [&] { return loadPathError(path); });
    if (loading.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
        // Release every open that blocks (a reader may open the FIFO more than once).
        while (loading.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
            const int writer = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
            if (writer >= 0) ::close(writer);
        }
        FAIL() << "the glTF loader blocked on a FIFO buffer";
    }
    EXPECT_THAT(loading.get(), HasSubstr("buffers[0].uri 'pipe.bin': "));
}

TEST(GltfHostile, ImageFileThatIsAFolderSaysSo) {
    const std::string dir = freshFolder("image-folder");
    std::filesystem::create_directories(dir + "/tex.png");
    TestGltf g = texturedTriangle({{"uri", "tex.png"}});
    const std::string path = test::writeTestFile("io_gltf/image-folder/scene.gltf", g.gltf());
    const auto warnings = loadWarnings(path);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_THAT(warnings[0], HasSubstr("images[0]: image file 'tex.png'"));
    EXPECT_THAT(warnings[0], HasSubstr("is a directory, expected a file"));
}

TEST(GltfHostile, DataUriInAMessageIsCut) {
    TestGltf g = TestGltf::triangle();
    std::string text = g.gltf();
    Json d = Json::parse(text);
    d["buffers"][0]["byteLength"] = 40;  // the data holds 44 bytes
    const std::string msg = loadError("data-uri.gltf", d.dump());
    EXPECT_THAT(msg, HasSubstr("data:application/octet-stream;base64,AAAA\u2026 (97 characters)"));
    EXPECT_LT(msg.size(), 400u) << msg;
    EXPECT_EQ(loader::abbreviateDataUris("uri 'data:image/png;base64," + std::string(5000, 'Q') +
                                         "' is bad"),
              "uri 'data:image/png;base64,QQQQ\u2026 (5022 characters)' is bad");
    EXPECT_EQ(loader::abbreviateDataUris("short data:a,b stays"), "short data:a,b stays");
}

TEST(GltfHostile, SchemaViolationsNameTheirPath) {
    auto error = [](const std::string& name, auto edit) {
        TestGltf g = TestGltf::triangle();
        edit(g.doc);
        return loadError(name, g.gltf());
    };
    EXPECT_THAT(error("scene-string.gltf", [](Json& d) { d["scene"] = "hello"; }),
                HasSubstr("scene-string.gltf: scene: expected an index (an integer in "
                          "0..2147483647), got the string 'hello'"));
    EXPECT_THAT(error("pbr-array.gltf",
                      [](Json& d) {
                          d["materials"] = Json::parse(R"([{"pbrMetallicRoughness": [1, 2]}])");
                      }),
                HasSubstr("pbr-array.gltf: materials[0].pbrMetallicRoughness: expected an "
                          "object, got an array"));
    EXPECT_THAT(error("texture-index.gltf",
                      [](Json& d) {
                          d["materials"] = Json::parse(
                              R"([{"pbrMetallicRoughness": {"baseColorTexture": {"index": -1}}}])");
                      }),
                HasSubstr("texture-index.gltf: materials[0].pbrMetallicRoughness."
                          "baseColorTexture.index: expected an index (an integer in "
                          "0..2147483647), got -1"));
    EXPECT_THAT(
        error("primitives-object.gltf",
              [](Json& d) { d["meshes"][0]["primitives"] = d["meshes"][0]["primitives"][0]; }),
        HasSubstr("primitives-object.gltf: meshes[0].primitives: expected an array, got "
                  "an object"));
    EXPECT_THAT(error("normal-scale.gltf",
                      [](Json& d) {
                          d["materials"] =
                              Json::parse(R"([{"normalTexture": {"index": 0, "scale": "big"}}])");
                      }),
                HasSubstr("normal-scale.gltf: materials[0].normalTexture.scale: expected a "
                          "number, got the string 'big'"));
    EXPECT_THAT(error("node-scale.gltf",
                      [](Json& d) {
                          d["nodes"][0]["scale"] = {1, "x", 1};
                      }),
                HasSubstr("node-scale.gltf: nodes[0].scale[1]: expected a number, got the string "
                          "'x'"));
    EXPECT_THAT(error("mode.gltf", [](Json& d) { d["meshes"][0]["primitives"][0]["mode"] = 9; }),
                HasSubstr("mode.gltf: meshes[0].primitives[0].mode: expected an integer in 0..6, "
                          "got 9"));
    EXPECT_THAT(error("no-attributes.gltf",
                      [](Json& d) { d["meshes"][0]["primitives"][0].erase("attributes"); }),
                HasSubstr("no-attributes.gltf: meshes[0].primitives[0].attributes: is missing"));
}

// glTF allows a zero scale and a singular matrix (a hidden node): warned, its meshes skipped.
TEST(GltfHostile, SingularNodeTransformIsWarnedAndSkipped) {
    for (const bool matrix : {false, true}) {
        SCOPED_TRACE(matrix);
        TestGltf g = TestGltf::triangle();
        g.doc["nodes"] = Json::parse(R"([{"children": [1]}, {"mesh": 0}])");
        if (matrix)
            g.doc["nodes"][0]["matrix"] = Json(std::vector<double>(16, 0.0));
        else
            g.doc["nodes"][0]["scale"] = {1, 0, 1};
        Scene scene;
        std::vector<std::string> warnings;
        EXPECT_TRUE(
            loadGltfInto(scene, writeFile("singular.gltf", g.gltf()), Mat4f::identity(), &warnings)
                .empty());
        ASSERT_EQ(warnings.size(), 1u);
        EXPECT_THAT(warnings[0], HasSubstr(matrix ? "singular.gltf: nodes[0].matrix: the "
                                                    "transform is singular"
                                                  : "singular.gltf: nodes[0].scale: the "
                                                    "transform is singular"));
    }
    // A small uniform scale is not singular.
    TestGltf g = TestGltf::triangle();
    g.doc["nodes"][0]["scale"] = {1e-6, 1e-6, 1e-6};
    Scene scene;
    EXPECT_EQ(loadGltfInto(scene, writeFile("tiny.gltf", g.gltf()), Mat4f::identity()).size(), 1u);
}

// Four vertices of a unit square facing +z, drawn as `mode` (5 strip, 6 fan), with or without
// the indices 0 1 2 3.
std::vector<uint32_t> squareIndices(int mode, bool indexed, Vec3f* normal) {
    TestGltf g;
    // Strip order: (0,0) (1,0) (0,1) (1,1); fan order: (0,0) (1,0) (1,1) (0,1).
    const float strip[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    const float fan[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    for (float v : mode == 5 ? strip : fan) test::append(g.bin, v);
    for (uint8_t i : {0, 1, 2, 3}) test::append(g.bin, i);
    g.doc = Json::parse(R"({
      "asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
      "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
        {"bufferView": 1, "componentType": 5121, "count": 4, "type": "SCALAR"}],
      "bufferViews": [{"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48,
                       "byteLength": 4}]})");
    g.doc["meshes"][0]["primitives"][0]["mode"] = mode;
    if (!indexed) g.doc["meshes"][0]["primitives"][0].erase("indices");
    const LoadedScene loaded =
        loadMeshFileScene(writeFile(fmt::format("mode{}-{}.glb", mode, indexed), g.glb()));
    const Mesh& mesh = loaded.scene.meshes.at(0);
    *normal = mesh.normals.at(3);
    return mesh.indices;
}

TEST(GltfHostile, TriangleStripsAndFansKeepTheirWinding) {
    for (const bool indexed : {true, false}) {
        SCOPED_TRACE(indexed);
        Vec3f normal;
        // Strip: triangle 1 (odd) is (v1, v3, v2), counter-clockwise like triangle 0.
        EXPECT_EQ(squareIndices(5, indexed, &normal), (std::vector<uint32_t>{0, 1, 2, 1, 3, 2}));
        test::expectNear(normal, {0, 0, 1});
        // Fan: (v1, v2, v0), (v2, v3, v0).
        EXPECT_EQ(squareIndices(6, indexed, &normal), (std::vector<uint32_t>{1, 2, 0, 2, 3, 0}));
        test::expectNear(normal, {0, 0, 1});
    }
}

// A file whose only primitive is POINTS fails as a scene; the warning naming the mode goes with
// the error, for the CLI to print before it.
TEST(GltfHostile, WarningsTravelWithTheError) {
    TestGltf g = TestGltf::triangle();
    g.doc["meshes"][0]["primitives"][0]["mode"] = 0;
    const std::string path = writeFile("points.gltf", g.gltf());
    try {
        loadMeshFileScene(path);
        ADD_FAILURE() << "expected an Error";
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("points.gltf: contains no triangles to render"));
        ASSERT_EQ(e.warnings.size(), 1u);
        EXPECT_THAT(e.warnings[0], HasSubstr("points.gltf: meshes[0] ('m') primitive 0: mode 0 "
                                             "(POINTS) draws no triangles, skipped"));
    }
    // A failure inside the loader carries the warnings collected before it.
    g.doc["meshes"][0]["primitives"].push_back(
        {{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"material", 5}});
    try {
        loadMeshFileScene(writeFile("points-then-bad.gltf", g.gltf()));
        ADD_FAILURE() << "expected an Error";
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("material 5 does not exist"));
        ASSERT_EQ(e.warnings.size(), 1u);
        EXPECT_THAT(e.warnings[0], HasSubstr("mode 0 (POINTS)"));
    }
}

}  // namespace
}  // namespace lucerna
