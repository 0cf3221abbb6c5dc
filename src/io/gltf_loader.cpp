// glTF 2.0 (.gltf, .glb) through tinygltf 2.7, with KHR_lights_punctual and cameras: the
// mapping of a glTF file onto the scene model.
//
// gltf_container.h reads and checks the container (GLB chunks, JSON syntax, nesting and the
// types of the properties read, buffer views inside their buffers, external buffers through
// loader::readWholeFile) and decodes images; this file checks everything it then reads:
// accessor ranges (through loader::bufferViewBytes, before any pointer is formed), component
// types, index ranges, node indices (the hierarchy must be a tree) and finite values, so that a
// hostile file gives an Error naming the file and the element, never a crash. Images are decoded
// lazily, only when a material uses them, with the right colour encoding (base colour and emissive
// maps are sRGB).
//
// Mapping (docs/scene-format.md, "glTF"):
// - one Mesh per TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN primitive (points and lines are
//   skipped with a warning; sparse accessors are applied); one Object per (node, primitive),
//   worldFromObject = worldFromFile · (node hierarchy, matrix or T·R·S); a node with a
//   singular transform (zero scale) has its subtree's meshes skipped with a warning;
// - missing normals → Mesh::computeNormals; TANGENT is kept; TEXCOORD_0 becomes (u, 1 − v),
//   since glTF puts the uv origin at the image's top left and Lucerna (like OpenGL and OBJ,
//   primitives.h) at its lower left;
// - pbrMetallicRoughness → Phong: diffuse = base·(1 − metallic), specular = lerp(0.04, base,
//   metallic), shininess = clamp(2/roughness⁴ − 2, 1, 2048), ambient = base, emission =
//   emissiveFactor × KHR_materials_emissive_strength, reflectivity = metallic·(1 − roughness)²,
//   opacity = base alpha for alphaMode BLEND (MASK renders opaque, with a warning), ior from
//   KHR_materials_ior (default 1.5);
// - lights point down their node's −z: directional, point and spot (Cone::Smooth); a missing
//   colour is white; point and spot lights use inverse-square attenuation with the range
//   window when `range` is given (0 or absent: infinite);
// - cameras look down their node's −z with +y up; perspective yfov (radians) → fovYDeg, a
//   missing zfar → 1000 × the size of the file's geometry (at most 2^24 × znear); orthographic ymag
//   → orthoHeight = 2·ymag; the camera's extras "aperture" and "focus_distance" → the thin lens.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "io/gltf_container.h"
#include "io/loader_util.h"
#include "io/scene_loader.h"

namespace lucerna {

namespace {

// glTF's primitive modes by value (glTF 2.0 §3.7.2.1; TINYGLTF_MODE_POINTS .. _TRIANGLE_FAN).
const char* modeName(int mode) {
    constexpr const char* kNames[] = {"POINTS",    "LINES",          "LINE_LOOP",   "LINE_STRIP",
                                      "TRIANGLES", "TRIANGLE_STRIP", "TRIANGLE_FAN"};
    static_assert(TINYGLTF_MODE_POINTS == 0 && TINYGLTF_MODE_TRIANGLE_FAN == 6);
    return mode >= 0 && mode < int(std::size(kNames)) ? kNames[mode] : "unknown";
}

class GltfImporter {
public:
    GltfImporter(Scene& scene, const std::string& path, const Mat4f& worldFromFile,
                 std::vector<std::string>* warnings)
        : scene_(scene), path_(path), worldFromFile_(worldFromFile), warnings_(warnings) {}

    std::vector<int> run() {
        file_ = loader::readGltfFile(path_, warnings_);
        traverse();
        return added_;
    }

private:
    // A checked view of an accessor's elements.
    struct View {
        const unsigned char* data = nullptr;  // null: all zeros (no bufferView)
        size_t stride = 0, count = 0;
        int componentType = 0, components = 0;
        bool normalized = false;
    };

    // accessors[index] as a View of `type` with one of `componentTypes`. Every byte range
    // (the accessor's, its sparse indices' and values') is checked by loader::bufferViewBytes
    // before a pointer is formed; a sparse accessor is applied to a copy, kept in sparse_.
    View view(int index, const std::string& what, int type, std::span<const int> componentTypes) {
        if (index < 0 || size_t(index) >= model_.accessors.size())
            fail("{}: {}: accessor {} does not exist (the file has {})", path_, what, index,
                 model_.accessors.size());
        const tinygltf::Accessor& a = model_.accessors[size_t(index)];
        const std::string owner = fmt::format("accessors[{}]", index);
        const std::string name = fmt::format("{} ({})", what, owner);
        if (a.type != type)
            fail("{}: {}: has type {}, expected {}", path_, name, a.type,
                 type == TINYGLTF_TYPE_SCALAR ? "SCALAR" : fmt::format("VEC{}", type));
        if (std::find(componentTypes.begin(), componentTypes.end(), a.componentType) ==
            componentTypes.end())
            fail("{}: {}: component type {} is not allowed here", path_, name, a.componentType);
        const std::string where = fmt::format("{}: {}", path_, what);  // the paths name owner
        View v;
        v.componentType = a.componentType;
        v.components = tinygltf::GetNumComponentsInType(uint32_t(a.type));
        v.normalized = a.normalized;
        v.count = a.count;
        const size_t elementSize =
            size_t(tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType))) *
            size_t(v.components);
        if (a.bufferView < 0) {
            // glTF 2.0: an accessor without a bufferView reads as zeros (or its sparse values)
            if (a.count > (size_t(1) << 24))
                fail("{}: {} elements without a bufferView is implausible", where, a.count);
        } else {
            const loader::ViewBytes bytes = loader::bufferViewBytes(
                model_, a.bufferView, a.byteOffset, a.count, elementSize, 0, where, owner);
            v.data = bytes.data;
            v.stride = bytes.stride;
        }
        if (a.sparse.isSparse) applySparse(a, v, elementSize, where, owner);
        return v;
    }

    // Replaces v by a copy of its elements with the sparse accessor's values substituted.
    void applySparse(const tinygltf::Accessor& a, View& v, size_t elementSize,
                     const std::string& where, const std::string& owner) {
        const auto& sparse = a.sparse;
        const std::string path = owner + ".sparse";
        if (sparse.count < 1 || size_t(sparse.count) > a.count)
            fail("{}: {}.count is {}, expected 1..{} (the accessor's count)", where, path,
                 sparse.count, a.count);
        if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0)
            fail("{}: {}: a byteOffset is negative", where, path);
        if (std::find(std::begin(kIndexTypes), std::end(kIndexTypes),
                      sparse.indices.componentType) == std::end(kIndexTypes))
            fail("{}: {}.indices.componentType {} is not an unsigned integer type", where, path,
                 sparse.indices.componentType);
        const size_t count = size_t(sparse.count);
        View indices;
        indices.componentType = sparse.indices.componentType;
        indices.count = count;
        indices.stride = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(indices.componentType)));
        indices.data = loader::bufferViewBytes(
                           model_, sparse.indices.bufferView, uint64_t(sparse.indices.byteOffset),
                           count, indices.stride, indices.stride, where, path + ".indices")
                           .data;
        const unsigned char* values =
            loader::bufferViewBytes(model_, sparse.values.bufferView,
                                    uint64_t(sparse.values.byteOffset), count, elementSize,
                                    elementSize, where, path + ".values")
                .data;
        std::vector<unsigned char>& copy = sparse_.emplace_back(a.count * elementSize, 0);
        if (v.data)
            for (size_t i = 0; i < a.count; ++i)
                std::memcpy(copy.data() + i * elementSize, v.data + i * v.stride, elementSize);
        for (size_t k = 0; k < count; ++k) {
            const uint32_t i = index(indices, k);
            if (i >= a.count)
                fail("{}: {}.indices: element {} is {}, the accessor has {} elements", where, path,
                     k, i, a.count);
            std::memcpy(copy.data() + size_t(i) * elementSize, values + k * elementSize,
                        elementSize);
        }
        v.data = copy.data();
        v.stride = elementSize;
    }

    static float component(const View& v, size_t element, int c) {
        if (!v.data) return 0.0f;
        const unsigned char* p = v.data + element * v.stride;
        switch (v.componentType) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: {
                float f;
                std::memcpy(&f, p + 4 * c, 4);
                return f;
            }
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                const float x = float(int8_t(p[c]));
                return v.normalized ? std::max(x / 127.0f, -1.0f) : x;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
                const float x = float(p[c]);
                return v.normalized ? x / 255.0f : x;
            }
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                int16_t s;
                std::memcpy(&s, p + 2 * c, 2);
                return v.normalized ? std::max(float(s) / 32767.0f, -1.0f) : float(s);
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                uint16_t s;
                std::memcpy(&s, p + 2 * c, 2);
                return v.normalized ? float(s) / 65535.0f : float(s);
            }
            default:
                return 0.0f;
        }
    }

    static uint32_t index(const View& v, size_t element) {
        if (!v.data) return 0;
        const unsigned char* p = v.data + element * v.stride;
        switch (v.componentType) {
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                return p[0];
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                uint16_t s;
                std::memcpy(&s, p, 2);
                return s;
            }
            default: {
                uint32_t i;
                std::memcpy(&i, p, 4);
                return i;
            }
        }
    }

    // The triangles of a TRIANGLE_STRIP or TRIANGLE_FAN over `v` (glTF 2.0 §3.7.2.1): strip
    // triangle i is (v[i], v[i + 1 + i % 2], v[i + 2 − i % 2]), so that odd triangles keep the
    // winding of even ones; fan triangle i is (v[i + 1], v[i + 2], v[0]).
    static std::vector<uint32_t> triangulate(int mode, const std::vector<uint32_t>& v) {
        std::vector<uint32_t> out;
        out.reserve(3 * (v.size() - 2));
        for (size_t i = 0; i + 2 < v.size(); ++i) {
            if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
                const size_t odd = i % 2;
                out.insert(out.end(), {v[i], v[i + 1 + odd], v[i + 2 - odd]});
            } else {
                out.insert(out.end(), {v[i + 1], v[i + 2], v[0]});
            }
        }
        return out;
    }

    static constexpr int kFloatOrNormalized[] = {
        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
        TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
        TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};
    static constexpr int kIndexTypes[] = {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                          TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                          TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT};

    // The Lucerna meshes (with their materials) of glTF mesh `index`, converted on first use.
    struct Part {
        int mesh, material;
    };
    const std::vector<Part>& meshParts(int meshIndex) {
        if (auto it = meshes_.find(meshIndex); it != meshes_.end()) return it->second;
        std::vector<Part> parts;
        const tinygltf::Mesh& gm = model_.meshes[size_t(meshIndex)];
        const std::string meshName = gm.name.empty() ? fmt::format("mesh{}", meshIndex) : gm.name;
        for (size_t p = 0; p < gm.primitives.size(); ++p) {
            const tinygltf::Primitive& prim = gm.primitives[p];
            const std::string what =
                fmt::format("meshes[{}] ('{}') primitive {}", meshIndex, meshName, p);
            const int mode = prim.mode == -1 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
            if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                mode != TINYGLTF_MODE_TRIANGLE_FAN) {
                loader::warn(warnings_, fmt::format("{}: {}: mode {} ({}) draws no triangles, "
                                                    "skipped",
                                                    path_, what, prim.mode, modeName(prim.mode)));
                continue;
            }
            auto attribute = [&](const char* name) {
                auto it = prim.attributes.find(name);
                return it == prim.attributes.end() ? -1 : it->second;
            };
            const int position = attribute("POSITION");
            if (position < 0) {
                loader::warn(warnings_,
                             fmt::format("{}: {}: has no POSITION, skipped", path_, what));
                continue;
            }
            Mesh mesh;
            mesh.name = gm.primitives.size() == 1 ? meshName : fmt::format("{}/{}", meshName, p);
            const View pos =
                view(position, what + " POSITION", TINYGLTF_TYPE_VEC3, kFloatOrNormalized);
            const size_t n = pos.count;
            if (n > (size_t(1) << 31))
                fail("{}: {}: {} vertices are more than Lucerna accepts", path_, what, n);
            mesh.positions.resize(n);
            for (size_t i = 0; i < n; ++i) {
                mesh.positions[i] = {component(pos, i, 0), component(pos, i, 1),
                                     component(pos, i, 2)};
                if (!isFinite(mesh.positions[i]))
                    fail("{}: {}: POSITION {} is ({}, {}, {}), expected finite numbers", path_,
                         what, i, mesh.positions[i].x, mesh.positions[i].y, mesh.positions[i].z);
            }
            // An optional attribute, with as many elements as POSITION; none when absent.
            auto vertexAttribute = [&](const char* name, int type) -> std::optional<View> {
                const int accessor = attribute(name);
                if (accessor < 0) return std::nullopt;
                const View v = view(accessor, what + " " + name, type, kFloatOrNormalized);
                if (v.count != n)
                    fail("{}: {}: {} has {} elements, POSITION has {}", path_, what, name, v.count,
                         n);
                return v;
            };
            if (const auto v = vertexAttribute("NORMAL", TINYGLTF_TYPE_VEC3)) {
                mesh.normals.resize(n);
                for (size_t i = 0; i < n; ++i)
                    mesh.normals[i] = normalize(
                        Vec3f{component(*v, i, 0), component(*v, i, 1), component(*v, i, 2)});
            }
            if (const auto v = vertexAttribute("TEXCOORD_0", TINYGLTF_TYPE_VEC2)) {
                mesh.uvs.resize(n);
                for (size_t i = 0; i < n; ++i)
                    mesh.uvs[i] = {component(*v, i, 0), 1.0f - component(*v, i, 1)};
            }
            if (const auto v = vertexAttribute("TANGENT", TINYGLTF_TYPE_VEC4)) {
                mesh.tangents.resize(n);
                for (size_t i = 0; i < n; ++i) {
                    mesh.tangents[i] = {component(*v, i, 0), component(*v, i, 1),
                                        component(*v, i, 2), component(*v, i, 3)};
                    if (!isFinite(mesh.tangents[i].xyz()) || !std::isfinite(mesh.tangents[i].w))
                        fail("{}: {}: TANGENT {} is NaN or infinite", path_, what, i);
                }
            }
            // The vertex sequence (the indices, or 0..n−1), then its triangles.
            std::vector<uint32_t> sequence;
            if (prim.indices >= 0) {
                const View v =
                    view(prim.indices, what + " indices", TINYGLTF_TYPE_SCALAR, kIndexTypes);
                sequence.resize(v.count);
                for (size_t i = 0; i < v.count; ++i) {
                    sequence[i] = index(v, i);
                    if (sequence[i] >= n)
                        fail(
                            "{}: {}: index {} (element {} of the indices) is out of range, the "
                            "primitive has {} vertices",
                            path_, what, sequence[i], i, n);
                }
            } else {
                sequence.resize(n);
                for (size_t i = 0; i < n; ++i) sequence[i] = uint32_t(i);
            }
            const char* source = prim.indices >= 0 ? "indices" : "vertices without indices";
            if (mode == TINYGLTF_MODE_TRIANGLES) {
                if (sequence.size() % 3 != 0)
                    fail("{}: {}: {} {}, expected a multiple of 3 for TRIANGLES", path_, what,
                         sequence.size(), source);
                mesh.indices = std::move(sequence);
            } else if (sequence.size() < 3) {
                loader::warn(warnings_,
                             fmt::format("{}: {}: {} {} make no {} triangle, skipped", path_, what,
                                         sequence.size(), source, modeName(mode)));
                continue;
            } else {
                mesh.indices = triangulate(mode, sequence);
            }
            if (mesh.normals.empty()) {
                mesh.computeNormals();
            } else if (std::any_of(mesh.normals.begin(), mesh.normals.end(),
                                   [](Vec3f v) { return v == Vec3f{}; })) {
                loader::warn(warnings_, fmt::format("{}: {}: zero or NaN normals, computing smooth "
                                                    "normals instead",
                                                    path_, what));
                mesh.computeNormals();
            }
            mesh.validate(path_ + ": " + what);
            const int material = materialIndex(prim.material, what);
            parts.push_back({scene_.addMesh(std::move(mesh)), material});
        }
        return meshes_[meshIndex] = std::move(parts);
    }

    static double extensionNumber(const tinygltf::ExtensionMap& extensions, const char* extension,
                                  const char* key, double fallback) {
        auto it = extensions.find(extension);
        if (it == extensions.end() || !it->second.IsObject() || !it->second.Has(key))
            return fallback;
        const tinygltf::Value& v = it->second.Get(key);
        return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
    }

    int materialIndex(int index, const std::string& what) {
        if (index < 0) {
            if (defaultMaterial_ < 0) defaultMaterial_ = scene_.addMaterial(Material{});
            return defaultMaterial_;
        }
        if (size_t(index) >= model_.materials.size())
            fail("{}: {}: material {} does not exist (the file has {})", path_, what, index,
                 model_.materials.size());
        if (auto it = materials_.find(index); it != materials_.end()) return it->second;
        const tinygltf::Material& gm = model_.materials[size_t(index)];
        const std::string name = gm.name.empty() ? fmt::format("material{}", index) : gm.name;
        const std::string where = fmt::format("materials[{}] ('{}')", index, name);
        const tinygltf::PbrMetallicRoughness& pbr = gm.pbrMetallicRoughness;
        auto finite = [&](double v, const char* field, double lo, double hi) {
            if (!std::isfinite(v) || v < lo || v > hi)
                fail("{}: {}: {} is {}, expected a number in [{}, {}]", path_, where, field, v, lo,
                     hi);
            return float(v);
        };
        if (pbr.baseColorFactor.size() != 4)
            fail("{}: {}: baseColorFactor has {} components, expected 4", path_, where,
                 pbr.baseColorFactor.size());
        Vec3f base;
        for (int c = 0; c < 3; ++c)
            base[c] = finite(pbr.baseColorFactor[size_t(c)], "baseColorFactor", 0, 1);
        const float alpha = finite(pbr.baseColorFactor[3], "baseColorFactor", 0, 1);
        const float metallic = finite(pbr.metallicFactor, "metallicFactor", 0, 1);
        const float roughness = finite(pbr.roughnessFactor, "roughnessFactor", 0, 1);
        Vec3f emissive{0.0f};
        if (!gm.emissiveFactor.empty()) {
            if (gm.emissiveFactor.size() != 3)
                fail("{}: {}: emissiveFactor has {} components, expected 3", path_, where,
                     gm.emissiveFactor.size());
            for (int c = 0; c < 3; ++c)
                emissive[c] = finite(gm.emissiveFactor[size_t(c)], "emissiveFactor", 0, 1);
        }
        const float strength =
            finite(extensionNumber(gm.extensions, "KHR_materials_emissive_strength",
                                   "emissiveStrength", 1.0),
                   "emissiveStrength", 0, 1e6);
        const float ior =
            finite(extensionNumber(gm.extensions, "KHR_materials_ior", "ior", 1.5), "ior", 0, 100);

        Material m;
        m.name = name;
        m.diffuse = base * (1.0f - metallic);
        m.specular = lerp(Vec3f{0.04f}, base, metallic);
        m.ambient = base;
        const float r4 = std::pow(std::max(roughness, 1e-3f), 4.0f);
        m.shininess = std::clamp(2.0f / r4 - 2.0f, 1.0f, 2048.0f);
        m.emission = emissive * strength;
        m.reflectivity = metallic * (1.0f - roughness) * (1.0f - roughness);
        m.ior = ior > 0 ? ior : 1.5f;
        m.doubleSided = gm.doubleSided;
        if (gm.alphaMode == "BLEND") {
            m.opacity = alpha;
        } else if (gm.alphaMode == "MASK") {
            loader::warn(warnings_, fmt::format("{}: {}: alphaMode MASK is not supported, "
                                                "rendering it opaque",
                                                path_, where));
        }
        m.diffuseMap = textureSlot(pbr.baseColorTexture, true, where + " baseColorTexture");
        m.emissionMap = textureSlot(gm.emissiveTexture, true, where + " emissiveTexture");
        const int result = scene_.addMaterial(std::move(m));
        materials_[index] = result;
        return result;
    }

    TextureSlot textureSlot(const tinygltf::TextureInfo& info, bool srgb, const std::string& what) {
        TextureSlot slot;
        if (info.index < 0) return slot;
        auto skip = [&](const std::string& why) {
            loader::warn(warnings_,
                         fmt::format("{}: {}: {}; ignoring the texture", path_, what, why));
            return TextureSlot{};
        };
        if (size_t(info.index) >= model_.textures.size())
            return skip(fmt::format("texture {} does not exist (the file has {})", info.index,
                                    model_.textures.size()));
        if (info.texCoord != 0)
            loader::warn(warnings_,
                         fmt::format("{}: {}: uses TEXCOORD_{}, Lucerna reads TEXCOORD_0", path_,
                                     what, info.texCoord));
        const tinygltf::Texture& texture = model_.textures[size_t(info.index)];
        const int source = texture.source;
        if (source < 0 || size_t(source) >= file_.images.size())
            return skip(fmt::format("textures[{}] has image {}, the file has {} images", info.index,
                                    source, file_.images.size()));
        const std::string key = fmt::format("{}#image{}", path_, source);
        slot.texture = loader::findTexture(scene_, key, srgb);
        if (slot.texture < 0) {
            try {
                slot.texture = loader::addTexture(
                    scene_, key, srgb, loader::decodeGltfImage(file_, path_, size_t(source), srgb));
            } catch (const Error& e) {
                return skip(e.what());
            }
        }
        if (texture.sampler >= 0 && size_t(texture.sampler) < model_.samplers.size()) {
            const int wrap = model_.samplers[size_t(texture.sampler)].wrapS;
            if (wrap == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) slot.wrap = TextureWrap::Clamp;
            if (wrap == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT)
                loader::warn(warnings_, fmt::format("{}: {}: MIRRORED_REPEAT is rendered as "
                                                    "REPEAT",
                                                    path_, what));
        }
        return slot;
    }

    Mat4f localTransform(const tinygltf::Node& node, size_t index) {
        const std::string where = fmt::format("{}: nodes[{}]", path_, index);
        auto checkFinite = [&](const std::vector<double>& v, const char* field) {
            for (double x : v)
                if (!std::isfinite(x) || std::abs(x) > 1e30)
                    fail("{}: {} has a NaN, infinite or absurd value", where, field);
        };
        Mat4f m;
        if (!node.matrix.empty()) {
            if (node.matrix.size() != 16)
                fail("{}: matrix has {} elements, expected 16", where, node.matrix.size());
            checkFinite(node.matrix, "matrix");
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c)
                    m.m[r][c] = float(node.matrix[size_t(c * 4 + r)]);  // column-major
            return m;
        }
        Mat4f t, r, s;
        if (!node.translation.empty()) {
            if (node.translation.size() != 3)
                fail("{}: translation has {} elements, expected 3", where, node.translation.size());
            checkFinite(node.translation, "translation");
            t = translate({float(node.translation[0]), float(node.translation[1]),
                           float(node.translation[2])});
        }
        if (!node.rotation.empty()) {
            if (node.rotation.size() != 4)
                fail("{}: rotation has {} elements, expected a quaternion of 4", where,
                     node.rotation.size());
            checkFinite(node.rotation, "rotation");
            double x = node.rotation[0], y = node.rotation[1], z = node.rotation[2],
                   w = node.rotation[3];
            const double len = std::sqrt(x * x + y * y + z * z + w * w);
            if (!(len > 1e-12)) fail("{}: rotation is a zero quaternion", where);
            x /= len, y /= len, z /= len, w /= len;
            r.m[0][0] = float(1 - 2 * (y * y + z * z));
            r.m[0][1] = float(2 * (x * y - z * w));
            r.m[0][2] = float(2 * (x * z + y * w));
            r.m[1][0] = float(2 * (x * y + z * w));
            r.m[1][1] = float(1 - 2 * (x * x + z * z));
            r.m[1][2] = float(2 * (y * z - x * w));
            r.m[2][0] = float(2 * (x * z - y * w));
            r.m[2][1] = float(2 * (y * z + x * w));
            r.m[2][2] = float(1 - 2 * (x * x + y * y));
        }
        if (!node.scale.empty()) {
            if (node.scale.size() != 3)
                fail("{}: scale has {} elements, expected 3", where, node.scale.size());
            checkFinite(node.scale, "scale");
            s = scale({float(node.scale[0]), float(node.scale[1]), float(node.scale[2])});
        }
        return t * r * s;
    }

    // Whether the upper 3×3 of `m` is singular: its determinant is zero relative to the cube
    // of its largest element (a uniform scale of any size is not singular).
    static bool isSingular(const Mat4f& m) {
        double largest = 0;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) largest = std::max(largest, std::abs(double(m.m[r][c])));
        if (!(largest > 0)) return true;
        auto e = [&](int r, int c) { return double(m.m[r][c]) / largest; };
        const double det = e(0, 0) * (e(1, 1) * e(2, 2) - e(1, 2) * e(2, 1)) -
                           e(0, 1) * (e(1, 0) * e(2, 2) - e(1, 2) * e(2, 0)) +
                           e(0, 2) * (e(1, 0) * e(2, 1) - e(1, 1) * e(2, 0));
        return std::abs(det) < 1e-12;
    }

    void traverse() {
        const size_t nodeCount = model_.nodes.size();
        for (size_t i = 0; i < nodeCount; ++i)
            for (int child : model_.nodes[i].children)
                if (child < 0 || size_t(child) >= nodeCount)
                    fail("{}: nodes[{}] has child {}, the file has {} nodes", path_, i, child,
                         nodeCount);
        std::vector<int> roots;
        if (model_.scenes.empty()) {
            std::vector<char> isChild(nodeCount, 0);
            for (const tinygltf::Node& n : model_.nodes)
                for (int child : n.children) isChild[size_t(child)] = 1;
            for (size_t i = 0; i < nodeCount; ++i)
                if (!isChild[i]) roots.push_back(int(i));
        } else {
            const int sceneIndex = model_.defaultScene >= 0 ? model_.defaultScene : 0;
            if (size_t(sceneIndex) >= model_.scenes.size())
                fail("{}: scene {} does not exist (the file has {})", path_, sceneIndex,
                     model_.scenes.size());
            roots = model_.scenes[size_t(sceneIndex)].nodes;
        }

        // Depth first, without recursion (a hostile file may nest deeply).
        std::vector<char> visited(nodeCount, 0);
        struct Pending {
            int node;
            Mat4f parent;
            bool collapsed;  // an ancestor's transform is singular
        };
        std::vector<Pending> stack;
        for (auto it = roots.rbegin(); it != roots.rend(); ++it)
            stack.push_back({*it, worldFromFile_, false});
        struct PendingCamera {
            int camera;
            Mat4f world;
            std::string nodeName;
        };
        std::vector<PendingCamera> cameras;
        while (!stack.empty()) {
            const auto [index, parent, parentCollapsed] = stack.back();
            stack.pop_back();
            if (index < 0 || size_t(index) >= nodeCount)
                fail("{}: the scene refers to node {}, the file has {} nodes", path_, index,
                     nodeCount);
            if (visited[size_t(index)])
                fail(
                    "{}: nodes[{}] is reached twice: the node hierarchy must be a tree (a node "
                    "with two parents, or a cycle)",
                    path_, index);
            visited[size_t(index)] = 1;
            const tinygltf::Node& node = model_.nodes[size_t(index)];
            const Mat4f local = localTransform(node, size_t(index));
            const Mat4f world = parent * local;
            const std::string nodeName =
                node.name.empty() ? fmt::format("node{}", index) : node.name;
            // glTF allows a zero scale (a hidden node) and a singular matrix; their geometry has
            // no area and no normal matrix, so the subtree's meshes are skipped.
            bool collapsed = parentCollapsed;
            if (!collapsed && isSingular(local)) {
                collapsed = true;
                loader::warn(warnings_,
                             fmt::format("{}: nodes[{}].{}: the transform is singular (a zero "
                                         "scale), the meshes of the node and its children are "
                                         "skipped",
                                         path_, index, node.matrix.empty() ? "scale" : "matrix"));
            }
            if (node.mesh >= 0 && !collapsed) {
                if (size_t(node.mesh) >= model_.meshes.size())
                    fail("{}: nodes[{}] has mesh {}, the file has {} meshes", path_, index,
                         node.mesh, model_.meshes.size());
                const std::vector<Part>& parts = meshParts(node.mesh);
                for (size_t p = 0; p < parts.size(); ++p)
                    added_.push_back(scene_.addObject(
                        parts[p].mesh, parts[p].material, world,
                        parts.size() == 1 ? nodeName : fmt::format("{}/{}", nodeName, p)));
            }
            if (auto ext = node.extensions.find("KHR_lights_punctual");
                ext != node.extensions.end()) {
                const tinygltf::Value& v = ext->second;
                if (!v.IsObject() || !v.Has("light") || !v.Get("light").IsNumber())
                    fail("{}: nodes[{}]: KHR_lights_punctual has no light index", path_, index);
                addLight(v.Get("light").GetNumberAsInt(), world, nodeName, size_t(index));
            }
            if (node.camera >= 0) cameras.push_back({node.camera, world, nodeName});
            for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
                stack.push_back({*it, world, collapsed});
        }

        Bounds3f bounds;
        for (int o : added_)
            bounds.expand(
                transformBounds(scene_.objects[size_t(o)].worldFromObject,
                                scene_.meshes[size_t(scene_.objects[size_t(o)].mesh)].bounds()));
        const float size = bounds.empty() ? 1.0f : std::max(length(bounds.extent()), 1e-3f);
        for (const PendingCamera& c : cameras) addCamera(c.camera, c.world, c.nodeName, size);
    }

    void addLight(int index, const Mat4f& world, const std::string& nodeName, size_t node) {
        if (index < 0 || size_t(index) >= model_.lights.size())
            fail("{}: nodes[{}] refers to light {}, the file has {} KHR_lights_punctual lights",
                 path_, node, index, model_.lights.size());
        const tinygltf::Light& gl = model_.lights[size_t(index)];
        const std::string where = fmt::format("{}: KHR_lights_punctual lights[{}]", path_, index);
        Light light;
        light.name = !gl.name.empty() ? gl.name : nodeName;
        Color3f color{1.0f};  // absent: white (tinygltf leaves the vector empty)
        if (gl.color.size() == 3) {
            color = {float(gl.color[0]), float(gl.color[1]), float(gl.color[2])};
        } else if (!gl.color.empty()) {
            fail("{}: color has {} components, expected 3", where, gl.color.size());
        }
        if (!isFinite(color) || color.x < 0 || color.y < 0 || color.z < 0)
            fail("{}: color must be finite and non-negative", where);
        light.setColor(color);
        if (!std::isfinite(gl.intensity) || gl.intensity < 0 || gl.intensity > 1e30)
            fail("{}: intensity is {}, expected a finite number >= 0", where, gl.intensity);
        light.intensity = float(gl.intensity);
        if (!std::isfinite(gl.range) || gl.range < 0)
            fail("{}: range is {}, expected a number > 0 (or none: infinite)", where, gl.range);
        const Vec3f position = world.point({0, 0, 0});
        const Vec3f direction = normalize(world.vector({0, 0, -1}));
        if (!isFinite(position) || direction == Vec3f{})
            fail("{}: the node transform of '{}' is degenerate", where, nodeName);
        if (gl.type == "directional") {
            light.shape = DirectionalLight{direction};
        } else if (gl.type == "point" || gl.type == "spot") {
            light.attenuation.model = Attenuation::Model::InverseSquare;
            if (gl.range > 0) light.attenuation.range = float(gl.range);
            if (gl.type == "point") {
                light.shape = PointLight{position};
            } else {
                const double inner = gl.spot.innerConeAngle, outer = gl.spot.outerConeAngle;
                if (!std::isfinite(inner) || !std::isfinite(outer) || inner < 0 ||
                    !(inner < outer) || outer > kPi / 2 + 1e-6)
                    fail(
                        "{}: spot cone inner {} and outer {} radians, expected 0 <= inner < outer "
                        "<= pi/2",
                        where, inner, outer);
                SpotLight s;
                s.position = position;
                s.direction = direction;
                s.cone = SpotLight::Cone::Smooth;
                s.innerDeg = degrees(float(inner));
                s.outerDeg = std::min(degrees(float(outer)), 90.0f);
                light.shape = s;
            }
        } else {
            loader::warn(warnings_,
                         fmt::format("{}: unknown light type '{}', skipped", where, gl.type));
            return;
        }
        scene_.lights.push_back(std::move(light));
    }

    void addCamera(int index, const Mat4f& world, const std::string& nodeName, float sceneSize) {
        if (index < 0 || size_t(index) >= model_.cameras.size())
            fail("{}: node '{}' refers to camera {}, the file has {} cameras", path_, nodeName,
                 index, model_.cameras.size());
        const tinygltf::Camera& gc = model_.cameras[size_t(index)];
        const std::string where = fmt::format("{}: cameras[{}]", path_, index);
        Camera c;
        c.name = !gc.name.empty() ? gc.name : nodeName;
        c.eye = world.point({0, 0, 0});
        c.target = c.eye + normalize(world.vector({0, 0, -1}));
        c.up = normalize(world.vector({0, 1, 0}));
        auto finite = [&](double v, const char* field) {
            if (!std::isfinite(v) || std::abs(v) > 1e30)
                fail("{}: {} is {}, expected a finite number", where, field, v);
            return float(v);
        };
        if (gc.type == "perspective") {
            c.projection = Camera::Projection::Perspective;
            c.fovYDeg = degrees(finite(gc.perspective.yfov, "yfov"));
            c.zNear = finite(gc.perspective.znear, "znear");
            const float zfar = finite(gc.perspective.zfar, "zfar");
            // Missing zfar: within the depth range a float depth buffer resolves.
            c.zFar = zfar > 0 ? zfar
                              : std::min(std::max(1000.0f * sceneSize, 1000.0f * c.zNear),
                                         float(c.zNear * Camera::kMaxFarOverNear));
        } else if (gc.type == "orthographic") {
            c.projection = Camera::Projection::Orthographic;
            c.orthoHeight = 2.0f * std::abs(finite(gc.orthographic.ymag, "ymag"));
            c.zNear = finite(gc.orthographic.znear, "znear");
            c.zFar = finite(gc.orthographic.zfar, "zfar");
        } else {
            loader::warn(warnings_,
                         fmt::format("{}: unknown camera type '{}', skipped", where, gc.type));
            return;
        }
        // The ray-traced methods' thin lens, from the camera's extras (glTF has no lens).
        if (gc.extras.IsObject())
            for (auto [key, field] : {std::pair{"aperture", &c.aperture},
                                      std::pair{"focus_distance", &c.focusDistance}}) {
                if (!gc.extras.Has(key)) continue;
                const tinygltf::Value& v = gc.extras.Get(key);
                if (!v.IsNumber() || !(v.GetNumberAsDouble() >= 0))
                    fail("{}: extras.{}: expected a number >= 0", where, key);
                *field = finite(v.GetNumberAsDouble(), key);
            }
        c.validate(where);
        scene_.cameras.push_back(std::move(c));
    }

    Scene& scene_;
    const std::string& path_;
    Mat4f worldFromFile_;
    std::vector<std::string>* warnings_;
    loader::GltfFile file_;
    const tinygltf::Model& model_ = file_.model;
    std::map<int, std::vector<Part>> meshes_;
    std::map<int, int> materials_;
    std::vector<std::vector<unsigned char>> sparse_;  // sparse accessors applied to copies
    int defaultMaterial_ = -1;
    std::vector<int> added_;
};

}  // namespace

std::vector<int> loadGltfInto(Scene& scene, const std::string& path, const Mat4f& worldFromFile,
                              std::vector<std::string>* warnings) {
    return GltfImporter(scene, path, worldFromFile, warnings).run();
}

}  // namespace lucerna
