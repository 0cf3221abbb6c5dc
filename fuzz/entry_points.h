// One input to one loader, as the libFuzzer targets (fuzz/*_fuzzer.cpp) and the regression test
// over the inputs the fuzzers found (tests/fuzz_regression_test.cpp) feed it. Each function
// returns when the loader accepts the input and throws lucerna::Error when it refuses it; any
// other exception, a crash, a sanitizer report, a hang or an allocation beyond the fuzzer's
// limit is a defect. Inputs over kMaxInput bytes are ignored (the loaders' own size limits are
// tested elsewhere; the fuzzers look for defects in parsing, not in reading large files).
// Loaders that read only from a path get the input as a file in a per-process temporary folder
// (under /dev/shm where there is one), removed at exit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace lucerna::fuzz {

inline constexpr size_t kMaxInput = size_t(1) << 20;
// The memory budget (core/memory_budget.h) the fuzz targets run under: what the loaders may
// allocate for one input, well below libFuzzer's RSS limit.
inline constexpr size_t kBudgetBytes = size_t(512) << 20;

// A TOML scene (parseTomlScene), as if it were a file in tests/data/io: its relative mesh and
// texture paths name that folder's files (checker2x2.png, lights.gltf, obj/two_materials.obj).
void tomlScene(const uint8_t* data, size_t size);
// A .gltf file (JSON) and a .glb file, loaded into an empty scene (loadGltfInto).
void gltf(const uint8_t* data, size_t size);
void glb(const uint8_t* data, size_t size);
// An OBJ file and its MTL (loadObjInto): the input up to its first kObjMtlSeparator byte is
// written to the OBJ file, the rest to kMtlName beside it (which the OBJ names with
// `mtllib m.mtl`); without a separator, the whole input is the OBJ and there is no MTL.
inline constexpr char kObjMtlSeparator = '\0';
inline constexpr const char* kMtlName = "m.mtl";
void objMtl(const uint8_t* data, size_t size);
// An image file in any format readImage reads (decodeImage: PNG, JPEG, TGA, BMP, HDR, PFM,
// EXR, told apart by their first bytes); an odd size decodes 8-bit colour as sRGB, an even one
// as linear.
void image(const uint8_t* data, size_t size);
// A saved view's JSON (parseSavedViewJson).
void savedView(const uint8_t* data, size_t size);
// The render settings alone (loader::readSettings, then RenderSettings::validate): a JSON
// object as a saved view's "settings" holds when the input starts with '{', otherwise the
// body of a TOML scene's [render] table.
void settings(const uint8_t* data, size_t size);

// The entry points by name ("toml", "gltf", "glb", "obj", "image", "view", "settings"), the
// names of the fuzz targets (fuzz_NAME) and of the folders of kept inputs
// (tests/data/fuzz/NAME); nullptr for an unknown name.
using EntryPoint = void (*)(const uint8_t*, size_t);
EntryPoint entryPoint(std::string_view name);

}  // namespace lucerna::fuzz
