// The glTF container (gltf_container.h has the contract). tinygltf 2.7 parses the JSON and
// loads buffers; before it sees the file:
// - a GLB's header and chunks are checked here (tinygltf 2.7 lets a BIN chunk run 8 bytes past
//   the declared length), and the JSON is parsed once with nlohmann::json for a line:column
//   syntax error and a nesting limit (tinygltf converts `extras` recursively);
// - SchemaCheck checks the types of the properties read on that JSON (tinygltf skips a value
//   of the wrong type silently), naming their JSON paths;
// - the `images` array is taken out of the JSON: tinygltf would decode bufferView images
//   without checking the view against its buffer, and with its own decoder. Images are
//   decoded by decodeGltfImage, on use, with image_io's decodeTexture on bytes read by
//   readWholeFile or checked by bufferViewBytes;
// - tinygltf's file callbacks are ExternalBuffers': external buffers resolved beside the glTF
//   and read by readWholeFile;
// - a KHR_lights_punctual spot light without its optional `spot` object gets an empty one
//   (tinygltf 2.7 rejects the whole file otherwise), i.e. the defaults inner 0, outer pi/4.
// After it: every buffer view must lie inside its buffer (accessors are checked on use, by the
// loader).
#include "io/gltf_container.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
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

// What a JSON value is, for "expected X, got Y" messages (a string is quoted, data URIs cut).
std::string describe(const Json& v) {
    switch (v.type()) {
        case Json::value_t::null:
            return "null";
        case Json::value_t::boolean:
            return v.get<bool>() ? "true" : "false";
        case Json::value_t::string: {
            std::string s = abbreviateDataUris(v.get_ref<const std::string&>());
            if (s.size() > 60) s = s.substr(0, 57) + "...";
            return fmt::format("the string '{}'", s);
        }
        case Json::value_t::object:
            return "an object";
        case Json::value_t::array:
            return "an array";
        default:
            return v.dump();  // a number
    }
}

// The types of the glTF 2.0 properties Lucerna or tinygltf 2.7 read, checked on the raw JSON:
// tinygltf skips a property of the wrong type silently or reports it as missing (`"scene":
// "hello"` becomes no scene, `pbrMetallicRoughness` as an array the defaults, `primitives` as
// an object no primitives, a `scale` of the wrong type "index is missing"). Every error names
// the JSON path ("nodes[2].scale") and what was expected.
class SchemaCheck {
public:
    explicit SchemaCheck(const std::string& where) : where_(where) {}

    void document(const Json& doc) {
        index(doc, "", "scene");
        each(doc, "", "scenes",
             [&](const Json& o, const std::string& p) { indices(o, p, "nodes"); });
        each(doc, "", "nodes", [&](const Json& o, const std::string& p) { node(o, p); });
        each(doc, "", "meshes", [&](const Json& o, const std::string& p) { mesh(o, p); });
        each(doc, "", "materials", [&](const Json& o, const std::string& p) { material(o, p); });
        each(doc, "", "textures", [&](const Json& o, const std::string& p) {
            index(o, p, "source");
            index(o, p, "sampler");
        });
        each(doc, "", "samplers", [&](const Json& o, const std::string& p) {
            for (const char* key : {"magFilter", "minFilter", "wrapS", "wrapT"})
                integer(o, p, key, 0, 65535);
        });
        each(doc, "", "accessors", [&](const Json& o, const std::string& p) { accessor(o, p); });
        each(doc, "", "bufferViews", [&](const Json& o, const std::string& p) {
            index(o, p, "buffer", true);
            index(o, p, "byteOffset", false, kSizeIndex);
            integer(o, p, "byteLength", 1, kMaxInteger, true);
            integer(o, p, "byteStride", 4, 252);
        });
        each(doc, "", "buffers", [&](const Json& o, const std::string& p) {
            integer(o, p, "byteLength", 1, kMaxInteger, true);
            string(o, p, "uri");
        });
        each(doc, "", "images", [&](const Json& o, const std::string& p) {
            string(o, p, "uri");
            index(o, p, "bufferView");
            string(o, p, "mimeType");
        });
        each(doc, "", "cameras", [&](const Json& o, const std::string& p) {
            string(o, p, "type", true);
            if (const Json* v = object(o, p, "perspective"))
                for (const char* key : {"yfov", "znear", "zfar", "aspectRatio"})
                    number(*v, p + ".perspective", key);
            if (const Json* v = object(o, p, "orthographic"))
                for (const char* key : {"xmag", "ymag", "znear", "zfar"})
                    number(*v, p + ".orthographic", key);
        });
        if (const Json* ext = object(doc, "", "extensions"))
            if (const Json* khr = object(*ext, "extensions", "KHR_lights_punctual"))
                each(*khr, "extensions.KHR_lights_punctual", "lights",
                     [&](const Json& o, const std::string& p) {
                         string(o, p, "type", true);
                         numbers(o, p, "color", 3);
                         number(o, p, "intensity");
                         number(o, p, "range");
                         if (const Json* spot = object(o, p, "spot"))
                             for (const char* key : {"innerConeAngle", "outerConeAngle"})
                                 number(*spot, p + ".spot", key);
                     });
    }

private:
    static constexpr int64_t kMaxInteger = std::numeric_limits<int64_t>::max();

    static std::string join(const std::string& path, std::string_view key) {
        return path.empty() ? std::string(key) : fmt::format("{}.{}", path, key);
    }

    [[noreturn]] void bad(const std::string& path, std::string_view expected, const Json& v) {
        fail("{}: {}: expected {}, got {}", where_, path, expected, describe(v));
    }

    // The member `key` of `o`, or null when absent; `required` makes absence an error.
    const Json* member(const Json& o, const std::string& path, const char* key, bool required) {
        auto it = o.find(key);
        if (it != o.end()) return &*it;
        if (required) fail("{}: {}: is missing", where_, join(path, key));
        return nullptr;
    }

    const Json* object(const Json& o, const std::string& path, const char* key,
                       bool required = false) {
        const Json* v = member(o, path, key, required);
        if (v && !v->is_object()) bad(join(path, key), "an object", *v);
        return v;
    }

    // Calls f(element, path) for each element of the array `key` (each must be an object).
    template <class F>
    void each(const Json& o, const std::string& path, const char* key, F&& f,
              bool required = false) {
        const Json* v = member(o, path, key, required);
        if (!v) return;
        const std::string p = join(path, key);
        if (!v->is_array()) bad(p, "an array", *v);
        for (size_t i = 0; i < v->size(); ++i) {
            const std::string element = fmt::format("{}[{}]", p, i);
            if (!(*v)[i].is_object()) bad(element, "an object", (*v)[i]);
            f((*v)[i], element);
        }
    }

    void integer(const Json& o, const std::string& path, const char* key, int64_t lo, int64_t hi,
                 bool required = false) {
        const Json* v = member(o, path, key, required);
        if (!v) return;
        const bool ok = v->is_number_unsigned() ? v->get<uint64_t>() <= uint64_t(hi)
                        : v->is_number_integer()
                            ? v->get<int64_t>() >= lo && v->get<int64_t>() <= hi
                            : false;
        if (ok && (lo <= 0 || !v->is_number_unsigned() || v->get<uint64_t>() >= uint64_t(lo)))
            return;
        if (hi == kMaxInteger) bad(join(path, key), fmt::format("an integer >= {}", lo), *v);
        bad(join(path, key), fmt::format("an integer in {}..{}", lo, hi), *v);
    }

    // An index or offset: an integer in 0..hi, the range of tinygltf's field (an int unless
    // `hi` says otherwise: a larger value would be cut to another index).
    static constexpr uint64_t kIntIndex = uint64_t(std::numeric_limits<int32_t>::max());
    static constexpr uint64_t kSizeIndex = std::numeric_limits<uint64_t>::max();
    void index(const Json& o, const std::string& path, const char* key, bool required = false,
               uint64_t hi = kIntIndex) {
        const Json* v = member(o, path, key, required);
        if (!v) return;
        const bool ok = v->is_number_unsigned() ? v->get<uint64_t>() <= hi
                        : v->is_number_integer()
                            ? v->get<int64_t>() >= 0 && uint64_t(v->get<int64_t>()) <= hi
                            : false;
        if (!ok)
            bad(join(path, key),
                hi == kSizeIndex ? std::string("an index (an integer >= 0)")
                                 : fmt::format("an index (an integer in 0..{})", hi),
                *v);
    }

    void indices(const Json& o, const std::string& path, const char* key) {
        const Json* v = member(o, path, key, false);
        if (!v) return;
        if (!v->is_array()) bad(join(path, key), "an array of indices", *v);
        for (size_t i = 0; i < v->size(); ++i)
            if (const Json& e = (*v)[i]; !e.is_number_unsigned())
                if (!e.is_number_integer() || e.get<int64_t>() < 0)
                    bad(fmt::format("{}[{}]", join(path, key), i), "an index (an integer >= 0)", e);
    }

    void number(const Json& o, const std::string& path, const char* key) {
        const Json* v = member(o, path, key, false);
        if (v && !v->is_number()) bad(join(path, key), "a number", *v);
    }

    void numbers(const Json& o, const std::string& path, const char* key, size_t count) {
        const Json* v = member(o, path, key, false);
        if (!v) return;
        const std::string expected = fmt::format("an array of {} numbers", count);
        if (!v->is_array()) bad(join(path, key), expected, *v);
        if (v->size() != count)
            fail("{}: {}: has {} elements, expected {}", where_, join(path, key), v->size(),
                 expected);
        for (size_t i = 0; i < count; ++i)
            if (!(*v)[i].is_number())
                bad(fmt::format("{}[{}]", join(path, key), i), "a number", (*v)[i]);
    }

    void string(const Json& o, const std::string& path, const char* key, bool required = false) {
        const Json* v = member(o, path, key, required);
        if (v && !v->is_string()) bad(join(path, key), "a string", *v);
    }

    void boolean(const Json& o, const std::string& path, const char* key) {
        const Json* v = member(o, path, key, false);
        if (v && !v->is_boolean()) bad(join(path, key), "true or false", *v);
    }

    void node(const Json& o, const std::string& p) {
        for (const char* key : {"camera", "mesh", "skin"}) index(o, p, key);
        indices(o, p, "children");
        numbers(o, p, "matrix", 16);
        numbers(o, p, "translation", 3);
        numbers(o, p, "rotation", 4);
        numbers(o, p, "scale", 3);
        if (const Json* ext = object(o, p, "extensions"))
            if (const Json* khr = object(*ext, p + ".extensions", "KHR_lights_punctual"))
                index(*khr, p + ".extensions.KHR_lights_punctual", "light", true);
    }

    void mesh(const Json& o, const std::string& p) {
        each(
            o, p, "primitives",
            [&](const Json& prim, const std::string& pp) {
                const Json* attributes = object(prim, pp, "attributes", true);
                for (auto it = attributes->begin(); it != attributes->end(); ++it)
                    index(*attributes, pp + ".attributes", it.key().c_str());
                index(prim, pp, "indices");
                index(prim, pp, "material");
                integer(prim, pp, "mode", 0, 6);
            },
            true);
    }

    void textureInfo(const Json& o, const std::string& path, const char* key,
                     const char* factor = nullptr) {
        const Json* info = object(o, path, key);
        if (!info) return;
        const std::string p = join(path, key);
        index(*info, p, "index", true);
        index(*info, p, "texCoord");
        if (factor) number(*info, p, factor);
    }

    void material(const Json& o, const std::string& p) {
        if (const Json* pbr = object(o, p, "pbrMetallicRoughness")) {
            const std::string pp = p + ".pbrMetallicRoughness";
            numbers(*pbr, pp, "baseColorFactor", 4);
            number(*pbr, pp, "metallicFactor");
            number(*pbr, pp, "roughnessFactor");
            textureInfo(*pbr, pp, "baseColorTexture");
            textureInfo(*pbr, pp, "metallicRoughnessTexture");
        }
        textureInfo(o, p, "normalTexture", "scale");
        textureInfo(o, p, "occlusionTexture", "strength");
        textureInfo(o, p, "emissiveTexture");
        numbers(o, p, "emissiveFactor", 3);
        string(o, p, "alphaMode");
        number(o, p, "alphaCutoff");
        boolean(o, p, "doubleSided");
    }

    void accessor(const Json& o, const std::string& p) {
        index(o, p, "bufferView");
        index(o, p, "byteOffset", false, kSizeIndex);
        integer(o, p, "componentType", 5120, 5126, true);
        boolean(o, p, "normalized");
        integer(o, p, "count", 1, kMaxInteger, true);
        string(o, p, "type", true);
        if (const Json* sparse = object(o, p, "sparse")) {
            const std::string sp = p + ".sparse";
            integer(*sparse, sp, "count", 1, std::numeric_limits<int32_t>::max(), true);
            const Json* idx = object(*sparse, sp, "indices", true);
            index(*idx, sp + ".indices", "bufferView", true);
            index(*idx, sp + ".indices", "byteOffset");
            integer(*idx, sp + ".indices", "componentType", 5121, 5125, true);
            const Json* values = object(*sparse, sp, "values", true);
            index(*values, sp + ".values", "bufferView", true);
            index(*values, sp + ".values", "byteOffset");
        }
    }

    const std::string& where_;
};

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

// tinygltf's file callbacks for external buffers (images never reach tinygltf): a uri is
// resolved beside the glTF file (never against the working folder, where tinygltf would look
// next) and read by readWholeFile (regular files only, at most the buffer's byteLength), so a
// FIFO, a folder or a device is refused with its kind instead of hanging or exhausting memory.
struct ExternalBuffers {
    const std::string* gltfPath = nullptr;
    std::vector<size_t> buffers;  // the buffers tinygltf reads from files, in reading order
    std::vector<uint64_t> byteLengths;
    size_t reads = 0;
    size_t failed = 0;  // the read that failed, when `error` is set
    std::string error;

    static bool exists(const std::string&, void*) { return true; }  // the read says why not
    static std::string expand(const std::string& uri, void* self) {
        return resolveBeside(*static_cast<ExternalBuffers*>(self)->gltfPath, uri);
    }
    static bool read(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void* self) {
        ExternalBuffers& files = *static_cast<ExternalBuffers*>(self);
        const size_t read = files.reads++;
        const uint64_t limit =
            read < files.byteLengths.size() ? files.byteLengths[read] : kMaxGltfBytes;
        try {
            const std::string bytes =
                readWholeFile(path, size_t(std::min<uint64_t>(limit, kMaxGltfBytes)));
            out->assign(bytes.begin(), bytes.end());
            return true;
        } catch (const Error& e) {
            files.error = e.what();
            files.failed = read;
            if (err) *err = e.what();
            return false;
        }
    }
    static bool write(std::string* err, const std::string&, const std::vector<unsigned char>&,
                      void*) {
        if (err) *err = "Lucerna never writes glTF files";
        return false;
    }
};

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

    SchemaCheck(where).document(doc);

    // The buffers tinygltf will read from files, in its order, for the file callbacks.
    ExternalBuffers external;
    external.gltfPath = &path;
    if (auto it = doc.find("buffers"); it != doc.end())
        for (size_t i = 0; i < it->size(); ++i) {
            const Json& buffer = (*it)[i];
            if (auto uri = buffer.find("uri"); uri != buffer.end() && !uri->empty() &&
                                               !tinygltf::IsDataURI(uri->get<std::string>())) {
                external.buffers.push_back(i);
                external.byteLengths.push_back(buffer["byteLength"].get<uint64_t>());
            }
        }

    // Take the images out (decoded on use) and give spot lights their `spot`.
    if (auto it = doc.find("images"); it != doc.end()) {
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
    gltf.SetFsCallbacks({&ExternalBuffers::exists, &ExternalBuffers::expand, &ExternalBuffers::read,
                         &ExternalBuffers::write, &external});
    std::string err, warning;
    const std::string baseDir;  // ExternalBuffers::expand resolves beside `path`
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
        warn(warnings, fmt::format("{}: {}", path, abbreviateDataUris(line)));
    });
    if (!external.error.empty()) {
        const size_t index = external.buffers[external.failed];
        fail("{}: buffers[{}].uri '{}': {}", path, index,
             abbreviateDataUris(doc["buffers"][index]["uri"].get<std::string>()), external.error);
    }
    if (!ok || !err.empty()) {
        std::string message;
        forEachLine(err, [&](const std::string& line) {
            message += (message.empty() ? "" : "; ") + abbreviateDataUris(line);
        });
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

ViewBytes bufferViewBytes(const tinygltf::Model& model, int64_t view, uint64_t byteOffset,
                          uint64_t count, uint64_t elementSize, uint64_t stride,
                          const std::string& where, const std::string& owner) {
    if (view < 0 || uint64_t(view) >= model.bufferViews.size())
        fail("{}: {}.bufferView: bufferView {} does not exist (the file has {})", where, owner,
             view, model.bufferViews.size());
    const tinygltf::BufferView& bv = model.bufferViews[size_t(view)];
    if (stride == 0) {
        stride = bv.byteStride ? bv.byteStride : elementSize;
        if (stride < elementSize)
            fail("{}: bufferViews[{}].byteStride {} is smaller than an element ({} bytes)", where,
                 view, bv.byteStride, elementSize);
    }
    const uint64_t length = bv.byteLength;
    if (byteOffset > length || (count > 0 && elementSize > length - byteOffset))
        fail(
            "{}: {}.byteOffset {} leaves no room for an element of {} bytes in bufferViews[{}] "
            "({} bytes)",
            where, owner, byteOffset, elementSize, view, length);
    // The first element fits; the other count − 1 must fit in what follows it.
    uint64_t span = 0;
    if (count > 1 && (__builtin_mul_overflow(count - 1, stride, &span) ||
                      span > length - byteOffset - elementSize)) {
        __extension__ using Wide = unsigned __int128;  // the exact need: below 2^128
        const Wide need = Wide(count - 1) * stride + byteOffset + elementSize;
        fail("{}: {}.count: {} elements at offset {} need {} bytes, bufferViews[{}] has {}", where,
             owner, count, byteOffset, need, view, length);
    }
    // readGltfFile checked that the view lies inside its buffer.
    return {model.buffers[size_t(bv.buffer)].data.data() + bv.byteOffset + byteOffset, stride};
}

std::string abbreviateDataUris(std::string_view text) {
    constexpr size_t kKeep = 4;  // characters of data kept after the header
    std::string out;
    size_t from = 0;
    for (size_t at; (at = text.find("data:", from)) != std::string_view::npos;) {
        size_t end = at;
        while (end < text.size() && !std::isspace(static_cast<unsigned char>(text[end])) &&
               text[end] != '\'' && text[end] != '"')
            ++end;
        const std::string_view uri = text.substr(at, end - at);
        const size_t comma = uri.find(',');
        const size_t keep = comma == std::string_view::npos ? 32 : comma + 1 + kKeep;
        out += text.substr(from, at - from);
        if (uri.size() > keep + 16) {
            out += uri.substr(0, keep);
            out += fmt::format("… ({} characters)", uri.size());
        } else {
            out += uri;
        }
        from = end;
    }
    out += text.substr(from);
    return out;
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
        if (const std::string problem = fileProblem(imageFile); !problem.empty())
            fail("{}: image file '{}' (resolved to '{}'): {}", name, s, imageFile, problem);
        const std::string bytes = readWholeFile(imageFile, kMaxGltfBytes);
        if (bytes.empty()) fail("{}: empty file", imageFile);
        return decodeTexture(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(),
                             imageFile, srgb);
    }
    auto bufferView = image.find("bufferView");
    if (bufferView == image.end() || !bufferView->is_number_integer())
        fail("{}: has neither a uri nor a bufferView", name);
    const int64_t index = bufferView->get<int64_t>();
    const tinygltf::Model& model = file.model;
    const uint64_t size = index >= 0 && size_t(index) < model.bufferViews.size()
                              ? model.bufferViews[size_t(index)].byteLength
                              : 0;
    const ViewBytes bytes =
        bufferViewBytes(model, index, 0, 1, size, size, path, fmt::format("images[{}]", source));
    return decodeTexture(bytes.data, size, name, srgb);
}

}  // namespace lucerna::loader
