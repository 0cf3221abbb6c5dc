// The glTF 2.0 container, checked before and after tinygltf 2.7 reads it (private to io; the
// mapping onto the scene model is gltf_loader.cpp's): a .gltf's JSON or a GLB's header and
// chunks, the JSON's syntax and nesting, the buffers, and the images, decoded on demand from
// data URIs, files beside the glTF or buffer views. Every defect gives an Error naming the file
// and the element, never a crash.
#pragma once

#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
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
// appended to `warnings` (when given), each prefixed with the path. Throws Error for a
// truncated or malformed GLB, JSON syntax errors (PATH:LINE:COLUMN), JSON nested deeper than
// 128 levels, tinygltf's errors, an asset version other than 2.x, a required extension this
// loader does not support, and a buffer view that runs past its buffer.
GltfFile readGltfFile(const std::string& path, std::vector<std::string>* warnings);

// Decodes images[source] of `file` (read from `path`) with image_io, as sRGB or linear: a
// base64 data URI, a file beside the glTF (percent-encoded URI), or a buffer view. Throws
// Error naming "PATH: images[N]".
TexelImage decodeGltfImage(const GltfFile& file, const std::string& path, size_t source, bool srgb);

}  // namespace lucerna::loader
