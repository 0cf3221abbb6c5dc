// The glTF 2.0 container, checked before and after tinygltf 2.7 reads it (private to io; the
// mapping onto the scene model is gltf_loader.cpp's): a .gltf's JSON or a GLB's header and
// chunks, the JSON's syntax and nesting, the buffers, and the images, decoded on demand from
// data URIs, files beside the glTF or buffer views. Every defect gives an Error naming the file
// and the element, never a crash.
#pragma once

#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/image.h"

namespace lucerna::loader {

// A glTF file as tinygltf read it, with its `images` array kept apart (tinygltf never sees
// it: it would decode bufferView images without checking the view against its buffer).
struct GltfFile {
    tinygltf::Model model;  // every buffer view lies inside its buffer
    nlohmann::json images = nlohmann::json::array();
};

// Reads `path` (.gltf or .glb, at most 2 GiB) and hands it to tinygltf; tinygltf's warnings are
// appended to `warnings` (when given), each prefixed with the path. External buffers are read
// by readWholeFile, resolved beside `path` (regular files of at most their byteLength). Throws
// Error for a truncated or malformed GLB, JSON syntax errors (PATH:LINE:COLUMN), JSON nested
// deeper than 128 levels, a property of the wrong type (naming its JSON path, e.g.
// "nodes[2].scale"), an external buffer that cannot be read ("buffers[0].uri 'x.bin': ..."),
// tinygltf's errors (data URIs cut), an asset version other than 2.x, a required extension
// this loader does not support, and a buffer view that runs past its buffer.
GltfFile readGltfFile(const std::string& path, std::vector<std::string>* warnings);

// The bytes of `count` elements of `elementSize` bytes, `stride` apart (0: the view's
// byteStride, or elementSize when it has none), that start `byteOffset` bytes into
// bufferViews[view]; the pointer is formed only after checking, with overflow-checked
// arithmetic, that the view exists, that the stride holds an element and that the last element
// ends inside the view (readGltfFile checked every view against its buffer). `owner` is the
// JSON path of the object holding the offset ("accessors[3]", "accessors[3].sparse.values");
// the Error, prefixed with `where`, names `owner.bufferView`, `owner.byteOffset` or
// `owner.count`, or the view's byteStride, with the sizes.
struct ViewBytes {
    const unsigned char* data;
    uint64_t stride;
};
ViewBytes bufferViewBytes(const tinygltf::Model& model, int64_t view, uint64_t byteOffset,
                          uint64_t count, uint64_t elementSize, uint64_t stride,
                          const std::string& where, const std::string& owner);

// `text` with every data URI in it cut to its header and four characters of data, with its
// length: "data:image/png;base64,iVBO… (5000 characters)", for messages.
std::string abbreviateDataUris(std::string_view text);

// Decodes images[source] of `file` (read from `path`) with image_io, as sRGB or linear: a
// base64 data URI, a file beside the glTF (percent-encoded URI), or a buffer view. Throws
// Error naming "PATH: images[N]".
TexelImage decodeGltfImage(const GltfFile& file, const std::string& path, size_t source, bool srgb);

}  // namespace lucerna::loader
