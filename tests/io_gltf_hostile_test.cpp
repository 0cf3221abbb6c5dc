// glTF and GLB files built to attack the loader (src/io/gltf_loader.cpp, gltf_container.cpp):
// accessor, index, sparse and image offsets near 2^64 or negative, external buffers that are
// FIFOs, folders or devices, schema violations tinygltf would accept, and the primitive modes.
// Each must give an Error naming the file and the JSON path (or a warning), never a crash, a
// hang or bytes from outside the buffer.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

#include "core/error.h"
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
    g.doc["bufferViews"] = Json::parse(
        R"([{"buffer": 0, "byteOffset": 0, "byteLength": 65536, "byteStride": 252}])");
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

}  // namespace
}  // namespace lucerna
