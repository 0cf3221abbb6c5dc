// The glTF container (gltf_container.h has the contract). tinygltf 2.7 parses the JSON and
// loads buffers; before it sees the file:
// - a GLB's header and chunks are checked here (tinygltf 2.7 lets a BIN chunk run 8 bytes past
//   the declared length), and the JSON is parsed once with nlohmann::json for a line:column
//   syntax error and a nesting limit (tinygltf converts `extras` recursively);
// - the `images` array is taken out of the JSON: tinygltf would decode bufferView images
//   without checking the view against its buffer, and with its own decoder. Images are
//   decoded by decodeGltfImage, on use, with image_io's decodeImage / readImage;
// - a KHR_lights_punctual spot light without its optional `spot` object gets an empty one
//   (tinygltf 2.7 rejects the whole file otherwise), i.e. the defaults inner 0, outer pi/4.
// After it: every buffer view must lie inside its buffer (accessors are checked on use, by the
// loader).
#include "io/gltf_container.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string_view>

#include "core/error.h"
#include "io/image_io.h"
#include "io/loader_util.h"

namespace lucerna::loader {

namespace {

using Json = nlohmann::json;

constexpr size_t kMaxGltfBytes = size_t(2) << 30;
// Deeper JSON than this is hostile: no exporter nests glTF beyond a dozen levels.
constexpr int kMaxJsonDepth = 128;
constexpr uint32_t kGlbMagic = 0x46546C67;   // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942;   // "BIN\0"

uint32_t readU32(std::string_view bytes, size_t offset) {
    uint32_t v;
    std::memcpy(&v, bytes.data() + offset, 4);
    return v;  // GLB is little-endian, as is every machine Lucerna builds for
}

struct GlbParts {
    std::string_view json;
    std::string_view bin;
    bool hasBin = false;
};

GlbParts splitGlb(const std::string& path, std::string_view bytes,
                  std::vector<std::string>* warnings) {
    if (bytes.size() < 12)
        fail("{}: truncated GLB: the file has {} bytes, the header alone needs 12", path,
             bytes.size());
    if (readU32(bytes, 0) != kGlbMagic) fail("{}: not a GLB file (no 'glTF' magic)", path);
    if (uint32_t version = readU32(bytes, 4); version != 2)
        fail("{}: GLB container version {}, expected 2", path, version);
    const uint64_t length = readU32(bytes, 8);
    if (length > bytes.size())
        fail("{}: truncated GLB: the header declares {} bytes, the file has {}", path, length,
             bytes.size());
    if (length < bytes.size())
        warn(warnings, fmt::format("{}: {} bytes after the GLB's declared length are "
                                   "ignored",
                                   path, bytes.size() - length));
    if (length < 20)
        fail("{}: truncated GLB: {} bytes leave no room for the JSON chunk", path, length);
    GlbParts parts;
    uint64_t offset = 12;
    for (int chunk = 0; offset < length; ++chunk) {
        if (offset + 8 > length)
            fail("{}: truncated GLB: {} stray bytes after chunk {}, expected a chunk header of 8",
                 path, length - offset, chunk - 1);
        const uint64_t chunkLength = readU32(bytes, size_t(offset));
        const uint32_t type = readU32(bytes, size_t(offset) + 4);
        if (offset + 8 + chunkLength > length)
            fail("{}: truncated GLB: chunk {} declares {} bytes, only {} remain", path, chunk,
                 chunkLength, length - offset - 8);
        const std::string_view data = bytes.substr(size_t(offset) + 8, size_t(chunkLength));
        if (chunk == 0) {
            if (type != kChunkJson) fail("{}: the first GLB chunk is not JSON", path);
            parts.json = data;
        } else if (chunk == 1 && type == kChunkBin) {
            parts.bin = data;
            parts.hasBin = true;
        }  // other chunk types are to be ignored (glTF 2.0 §4.4.3)
        offset += 8 + chunkLength;
    }
    if (parts.json.empty()) fail("{}: the GLB's JSON chunk is empty", path);
    return parts;
}

// Rebuilds a GLB around new JSON text (the original BIN chunk is kept byte for byte).
std::vector<unsigned char> buildGlb(std::string_view json, const GlbParts& parts) {
    auto put32 = [](std::vector<unsigned char>& out, uint32_t v) {
        unsigned char b[4];
        std::memcpy(b, &v, 4);
        out.insert(out.end(), b, b + 4);
    };
    const size_t jsonLength = (json.size() + 3) & ~size_t(3);
    const size_t binLength = (parts.bin.size() + 3) & ~size_t(3);
    const bool bin = parts.hasBin && binLength > 0;
    const size_t total = 12 + 8 + jsonLength + (bin ? 8 + binLength : 0);
    std::vector<unsigned char> out;
    out.reserve(total);
    put32(out, kGlbMagic);
    put32(out, 2);
    put32(out, uint32_t(total));
    put32(out, uint32_t(jsonLength));
    put32(out, kChunkJson);
    out.insert(out.end(), json.begin(), json.end());
    out.resize(20 + jsonLength, ' ');
    if (bin) {
        put32(out, uint32_t(binLength));
        put32(out, kChunkBin);
        out.insert(out.end(), parts.bin.begin(), parts.bin.end());
        out.resize(total, 0);
    }
    return out;
}

// Deepest nesting of arrays and objects in JSON text (strings skipped). Returns the offset of
// the first character beyond `limit` in *where.
int jsonDepth(std::string_view text, int limit, size_t* where) {
    int depth = 0, deepest = 0;
    bool inString = false;
    for (size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (inString) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                inString = false;
            continue;
        }
        if (c == '"')
            inString = true;
        else if (c == '[' || c == '{') {
            deepest = std::max(deepest, ++depth);
            if (depth > limit) {
                *where = i;
                return depth;
            }
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return deepest;
}

// Base64 of a data URI (RFC 4648; whitespace is not allowed in URIs and is rejected).
bool decodeBase64(std::string_view in, std::vector<unsigned char>& out) {
    auto value = [](char c) -> int {
        if (c >= 'A' && c <= 'Z') return c - 'A';
        if (c >= 'a' && c <= 'z') return c - 'a' + 26;
        if (c >= '0' && c <= '9') return c - '0' + 52;
        if (c == '+' || c == '-') return 62;
        if (c == '/' || c == '_') return 63;
        return -1;
    };
    while (!in.empty() && in.back() == '=') in.remove_suffix(1);
    out.clear();
    out.reserve(in.size() * 3 / 4);
    uint32_t bits = 0;
    int count = 0;
    for (char c : in) {
        const int v = value(c);
        if (v < 0) return false;
        bits = (bits << 6) | uint32_t(v);
        if (++count == 4) {
            out.push_back((bits >> 16) & 0xFF);
            out.push_back((bits >> 8) & 0xFF);
            out.push_back(bits & 0xFF);
            bits = 0;
            count = 0;
        }
    }
    if (count == 1) return false;
    if (count == 2) out.push_back((bits >> 4) & 0xFF);
    if (count == 3) {
        out.push_back((bits >> 10) & 0xFF);
        out.push_back((bits >> 2) & 0xFF);
    }
    return true;
}

std::string percentDecode(std::string_view uri) {
    std::string out;
    for (size_t i = 0; i < uri.size(); ++i) {
        auto hex = [](char c) {
            return c >= '0' && c <= '9'   ? c - '0'
                   : c >= 'a' && c <= 'f' ? c - 'a' + 10
                   : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                          : -1;
        };
        if (uri[i] == '%' && i + 2 < uri.size() && hex(uri[i + 1]) >= 0 && hex(uri[i + 2]) >= 0) {
            out += char(hex(uri[i + 1]) * 16 + hex(uri[i + 2]));
            i += 2;
        } else {
            out += uri[i];
        }
    }
    return out;
}
// Calls f(line) for each non-empty line of tinygltf's error or warning text, trailing spaces
// and carriage returns removed.
template <class F>
void forEachLine(const std::string& text, F&& f) {
    size_t start = 0;
    while (start < text.size()) {
        size_t end = text.find('\n', start);
        if (end == std::string::npos) end = text.size();
        std::string line = text.substr(start, end - start);
        while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
        if (!line.empty()) f(line);
        start = end + 1;
    }
}

// The extensions this loader understands when a file lists them as required.
constexpr std::string_view kSupportedRequired[] = {"KHR_lights_punctual",
                                                   "KHR_materials_emissive_strength",
                                                   "KHR_materials_ior", "KHR_mesh_quantization"};

// Every buffer view must lie inside its buffer.
void checkBuffers(const tinygltf::Model& model, const std::string& path) {
    for (size_t i = 0; i < model.bufferViews.size(); ++i) {
        const tinygltf::BufferView& bv = model.bufferViews[i];
        if (bv.buffer < 0 || size_t(bv.buffer) >= model.buffers.size())
            fail("{}: bufferViews[{}] refers to buffer {}, the file has {} buffers", path, i,
                 bv.buffer, model.buffers.size());
        const size_t size = model.buffers[size_t(bv.buffer)].data.size();
        if (bv.byteOffset > size || bv.byteLength > size - bv.byteOffset)
            fail("{}: bufferViews[{}] (bytes {} to {}) runs past the end of buffer {} ({} bytes)",
                 path, i, bv.byteOffset, uint64_t(bv.byteOffset) + bv.byteLength, bv.buffer, size);
    }
}

}  // namespace

GltfFile readGltfFile(const std::string& path, std::vector<std::string>* warnings) {
    GltfFile file;
    const std::string bytes = readWholeFile(path, kMaxGltfBytes);
    const bool binary = bytes.size() >= 4 && readU32(bytes, 0) == kGlbMagic;
    if (!binary && lowerExtension(path) == ".glb")
        fail("{}: not a GLB file (no 'glTF' magic at the start)", path);
    if (bytes.empty()) fail("{}: the file is empty", path);
    GlbParts parts;
    if (binary) parts = splitGlb(path, bytes, warnings);
    const std::string_view text = binary ? parts.json : std::string_view(bytes);
    const std::string where = binary ? path + " (JSON chunk)" : path;

    // Parse once here, for the position of a syntax error and the nesting limit.
    size_t deepAt = 0;
    if (jsonDepth(text, kMaxJsonDepth, &deepAt) > kMaxJsonDepth)
        fail("{}:{}: JSON nested deeper than {} levels", where, lineColumn(text, deepAt),
             kMaxJsonDepth);
    Json doc;
    try {
        doc = Json::parse(text);
    } catch (const Json::parse_error& e) {
        fail("{}:{}: invalid JSON: {}", where, lineColumn(text, e.byte > 0 ? e.byte - 1 : 0),
             jsonErrorMessage(e));
    } catch (const Json::exception& e) {  // e.g. out_of_range for a number beyond double
        fail("{}: invalid JSON: {}", where, jsonErrorMessage(e));
    }
    if (!doc.is_object()) fail("{}: the JSON document is not an object", where);
    if (auto asset = doc.find("asset"); asset == doc.end() || !asset->is_object())
        fail("{}: has no `asset` object, expected one with a version", where);

    // Take the images out (decoded on use) and give spot lights their `spot`.
    if (auto it = doc.find("images"); it != doc.end()) {
        if (!it->is_array()) fail("{}: `images` is not an array", where);
        file.images = std::move(*it);
        doc.erase(it);
    }
    if (auto ext = doc.find("extensions"); ext != doc.end() && ext->is_object())
        if (auto khr = ext->find("KHR_lights_punctual"); khr != ext->end() && khr->is_object())
            if (auto lights = khr->find("lights"); lights != khr->end() && lights->is_array())
                for (Json& light : *lights)
                    if (light.is_object() && light.value("type", Json()) == "spot" &&
                        !light.contains("spot"))
                        light["spot"] = Json::object();
    const std::string patched = doc.dump();
    if (patched.size() > std::numeric_limits<unsigned int>::max() / 2)
        fail("{}: the JSON is too large", where);

    // Hand the patched file to tinygltf, with an image loader that loads nothing.
    tinygltf::TinyGLTF gltf;
    gltf.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int,
                           const unsigned char*, int, void*) { return true; },
                        nullptr);
    std::string err, warning;
    const std::string baseDir = std::filesystem::path(path).parent_path().string();
    bool ok = false;
    if (binary) {
        const std::vector<unsigned char> glb = buildGlb(patched, parts);
        ok = gltf.LoadBinaryFromMemory(&file.model, &err, &warning, glb.data(),
                                       static_cast<unsigned int>(glb.size()), baseDir);
    } else {
        ok = gltf.LoadASCIIFromString(&file.model, &err, &warning, patched.c_str(),
                                      static_cast<unsigned int>(patched.size()), baseDir);
    }
    forEachLine(warning, [&](const std::string& line) {
        warn(warnings, fmt::format("{}: {}", path, line));
    });
    if (!ok || !err.empty()) {
        std::string message;
        forEachLine(
            err, [&](const std::string& line) { message += (message.empty() ? "" : "; ") + line; });
        fail("{}: {}", path, message.empty() ? "tinygltf could not load the file" : message);
    }
    const tinygltf::Model& model = file.model;
    if (!model.asset.version.starts_with("2."))
        fail("{}: asset.version is '{}', expected glTF 2.x", path, model.asset.version);
    for (const std::string& ext : model.extensionsRequired)
        if (std::find(std::begin(kSupportedRequired), std::end(kSupportedRequired), ext) ==
            std::end(kSupportedRequired))
            fail("{}: requires the glTF extension '{}', which Lucerna does not support", path, ext);
    checkBuffers(model, path);
    return file;
}

TexelImage decodeGltfImage(const GltfFile& file, const std::string& path, size_t source,
                           bool srgb) {
    const Json& image = file.images[source];
    const std::string name = fmt::format("{}: images[{}]", path, source);
    if (!image.is_object()) fail("{}: is not an object", name);
    if (auto uri = image.find("uri"); uri != image.end()) {
        if (!uri->is_string()) fail("{}: uri is not a string", name);
        const std::string& s = uri->get_ref<const std::string&>();
        if (s.starts_with("data:")) {
            const size_t comma = s.find(',');
            if (comma == std::string::npos ||
                s.substr(0, comma).find(";base64") == std::string::npos)
                fail("{}: only base64 data URIs are supported", name);
            std::vector<unsigned char> data;
            if (!decodeBase64(std::string_view(s).substr(comma + 1), data))
                fail("{}: invalid base64 in the data URI", name);
            return decodeTexture(data.data(), data.size(), name, srgb);
        }
        const std::string imageFile = resolveBeside(path, percentDecode(s));
        if (!isRegularFile(imageFile))
            fail("{}: image file '{}' not found (resolved to '{}')", name, s, imageFile);
        return readTexture(imageFile, srgb);
    }
    auto bufferView = image.find("bufferView");
    if (bufferView == image.end() || !bufferView->is_number_integer())
        fail("{}: has neither a uri nor a bufferView", name);
    const int64_t index = bufferView->get<int64_t>();
    const tinygltf::Model& model = file.model;
    if (index < 0 || size_t(index) >= model.bufferViews.size())
        fail("{}: bufferView {} does not exist (the file has {})", name, index,
             model.bufferViews.size());
    const tinygltf::BufferView& bv = model.bufferViews[size_t(index)];
    // readGltfFile checked that the view lies inside its buffer.
    return decodeTexture(model.buffers[size_t(bv.buffer)].data.data() + bv.byteOffset,
                         bv.byteLength, name, srgb);
}

}  // namespace lucerna::loader
