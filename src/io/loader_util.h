// Private helpers shared by the scene loaders (scene_loader, toml_scene, gltf_loader,
// obj_loader): reading whole files, resolving relative paths, deduplicated texture loading and
// the mesh-file dispatch by extension. Not part of the library's interface.
#pragma once

#include <exception>
#include <iterator>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "core/range.h"
#include "math/transform.h"
#include "scene/scene.h"

namespace lucerna::loader {

// Numeric constraints (core/range.h), by their old names.
using lucerna::kAnyNumber;
using lucerna::kNonNegative;
using lucerna::kPositive;
using lucerna::Range;

// The accepted mesh file extensions, for messages.
inline constexpr const char* kMeshExtensions = ".obj, .gltf or .glb";

// The whole file as bytes. Throws Error "PATH: REASON" with fileProblem's reason for anything
// but a readable regular file, or for one larger than `maxBytes` (hostile input must not
// exhaust memory). Never blocks on a FIFO: the file is opened non-blocking and checked with
// fstat before the first read. Cost: one stat, one open, reads of the file's size.
std::string readWholeFile(const std::string& path, size_t maxBytes = size_t(2) << 30);

// The extension with its dot, lower case ("model.GLB" → ".glb"); empty when there is none.
std::string lowerExtension(const std::string& path);
// The file name without folder and extension ("a/b/chair.obj" → "chair").
std::string fileStem(const std::string& path);
// `relative` resolved against the folder of the file `base` (an absolute `relative` stays as
// it is), lexically normalised.
std::string resolveBeside(const std::string& base, const std::string& relative);
// Why `path` cannot be read as a file, for messages: "not found", "is a directory, expected a
// file", "is not a regular file (FIFO)" (or character device, block device, socket),
// "symlink loop", "permission denied", or the system's reason; empty for a regular file this
// process may read. Never opens the file (stat and access only), so never blocks.
std::string fileProblem(const std::string& path);
// Whether `path` is (or links to) a regular file; fileProblem says why not.
bool isRegularFile(const std::string& path);

// Index of the texture loaded from `path` (readImage) with the given colour encoding, loading
// it on first use; two requests for the same normalised path and encoding share one texture.
// Throws readImage's Error.
int addTextureFile(Scene& scene, const std::string& path, bool srgb);
// Index of an in-memory texture known by `key` (e.g. "model.glb#image2"), adding `image`
// when no texture with that key and encoding exists yet.
int findTexture(const Scene& scene, const std::string& key, bool srgb);
int addTexture(Scene& scene, const std::string& key, bool srgb, TexelImage image);

// `v` as it is when it has unit length to float precision (|v|² within 4 ulps of 1), else
// normalize(v). Normalising a unit vector again can change its last bits, so a direction or a
// normal a writer took from the scene model (scene_writer.h) loads back bit for bit.
inline Vec3f unitVector(Vec3f v) {
    const float len2 = dot(v, v);
    constexpr float kUlps = 4 * std::numeric_limits<float>::epsilon();
    return len2 >= 1.0f - kUlps && len2 <= 1.0f + kUlps ? v : normalize(v);
}

// Appends `message` to `warnings` when the caller asked for them.
void warn(std::vector<std::string>* warnings, std::string message);

// Returns load(). An Error it throws leaves carrying the warnings that reached `warnings`
// during the call (moved into Error::warnings, in front of those it already carries), so that
// a caller that prints warnings only after a successful load still shows them with the error.
template <class F>
decltype(auto) keepingWarnings(std::vector<std::string>* warnings, F&& load) {
    const size_t before = warnings ? warnings->size() : 0;
    try {
        return load();
    } catch (Error& e) {
        if (warnings && warnings->size() > before) {
            e.warnings.insert(e.warnings.begin(),
                              std::make_move_iterator(warnings->begin() + long(before)),
                              std::make_move_iterator(warnings->end()));
            warnings->resize(before);
        }
        throw;
    }
}

// Loads a mesh file (.obj, .gltf, .glb) into `scene`; throws Error for another extension.
std::vector<int> loadMeshFileInto(Scene& scene, const std::string& path, const Mat4f& worldFromFile,
                                  std::vector<std::string>* warnings);

// Text from a file for a message: bytes outside printable ASCII become '?', so a binary file's
// garbage cannot garble the terminal.
inline std::string printable(std::string_view text) {
    std::string out(text);
    for (char& c : out)
        if (c < 0x20 || c > 0x7e) c = '?';
    return out;
}

// "line:column" (1-based) of byte `offset` in `text`, for formats whose parser reports
// offsets.
std::string lineColumn(std::string_view text, size_t offset);

// nlohmann::json's exception message without its "[json.exception.parse_error.101] " prefix
// and its own position ("at line 3, column 5: "), which the caller's PATH:LINE:COLUMN replaces.
std::string jsonErrorMessage(const std::exception& e);

// Joins names with ", " for "expected one of: ..." messages.
std::string joinNames(const std::vector<std::string>& names);

}  // namespace lucerna::loader
