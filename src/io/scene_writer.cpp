// Scene → TOML + OBJ + images (scene_writer.h has the layout and the contracts).
//
// The TOML is built as text, key by key in the order docs/scene-format.md lists them, so the
// file reads like a hand-written one: top-level keys, [render], [[cameras]], [fog],
// [[materials]], [[objects]], [[lights]]. Values that equal the loader's defaults are still
// written where they describe the element (a light's colours, a camera's planes), so that
// each table can be read alone.
#include "io/scene_writer.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>
#include <utility>

#include "core/error.h"
#include "io/image_io.h"
#include "io/loader_util.h"
#include "io/settings_json.h"

namespace lucerna {

namespace fs = std::filesystem;

std::string floatText(float f) {
    if (!std::isfinite(f)) fail("cannot write {} (a scene file holds finite numbers only)", f);
    if (f == 0.0f) return std::signbit(f) ? "-0.0" : "0";
    char text[64];
    auto written = std::to_chars(text, text + sizeof text, f);
    double d = 0;
    const bool exact = std::from_chars(text, written.ptr, d).ec == std::errc() &&
                       std::bit_cast<uint32_t>(float(d)) == std::bit_cast<uint32_t>(f);
    if (!exact) written = std::to_chars(text, text + sizeof text, double(f));  // exact double
    std::string s(text, written.ptr);
    // A long run of digits without '.' or 'e' could overflow a TOML integer: use an exponent.
    if (s.find_first_of(".e") == std::string::npos && s.size() > 15) {
        written = std::to_chars(text, text + sizeof text, double(f), std::chars_format::scientific);
        s.assign(text, written.ptr);
    }
    return s;
}

namespace {

std::string vec3Text(Vec3f v) {
    return fmt::format("[{}, {}, {}]", floatText(v.x), floatText(v.y), floatText(v.z));
}
std::string vec2Text(Vec2f v) {
    return fmt::format("[{}, {}]", floatText(v.x), floatText(v.y));
}

// A TOML basic string: quotes, backslashes and control characters escaped.
std::string tomlString(std::string_view s) {
    std::string out = "\"";
    for (const char c : s) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (u < 0x20 || u == 0x7f) {
            out += fmt::format("\\u{:04X}", unsigned(u));
        } else {
            out += c;
        }
    }
    return out + "\"";
}

// A file-name-safe form of an element's name: letters, digits, '-' and '_' kept, the rest '_',
// at most 40 characters.
std::string fileSafe(std::string_view name) {
    std::string out;
    for (const char c : name.substr(0, 40))
        out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
    return out;
}

// A [render] value from the settings JSON (numbers as nlohmann holds them: integers, or the
// double that reads back as the setting's float).
std::string jsonValueText(const nlohmann::ordered_json& v, const std::string& key) {
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    if (v.is_number_integer()) return std::to_string(v.get<int64_t>());
    if (v.is_number_unsigned()) return std::to_string(v.get<uint64_t>());
    if (v.is_number_float()) {
        const double d = v.get<double>();
        if (!std::isfinite(d)) fail("[render] {}: cannot write {}", key, d);
        char text[64];
        const auto written = std::to_chars(text, text + sizeof text, d);
        std::string s(text, written.ptr);
        if (s.find_first_of(".e") == std::string::npos) s += ".0";
        return s;
    }
    if (v.is_string()) return tomlString(v.get<std::string>());
    if (v.is_array()) {  // a colour
        std::string s = "[";
        for (size_t i = 0; i < v.size(); ++i)
            s += (i ? ", " : "") + jsonValueText(v[i], fmt::format("{}[{}]", key, i));
        return s + "]";
    }
    fail("[render] {}: a setting of this kind cannot be written to a scene file", key);
}

// Every value of `value` that differs from `fallback`'s under a dotted key; a group that is
// unset by default (the fog override) and set in `value` is taken whole.
void changedLeaves(const nlohmann::ordered_json& value, const nlohmann::ordered_json& fallback,
                   const std::string& prefix, nlohmann::ordered_json& out) {
    for (const auto& [key, v] : value.items()) {
        const std::string name = prefix + key;
        const bool hasDefault = fallback.is_object() && fallback.contains(key);
        const nlohmann::ordered_json def = hasDefault ? fallback.at(key) : nlohmann::ordered_json();
        if (hasDefault && def == v) continue;
        if (v.is_null()) fail("[render] {}: an unset value differs from the default", name);
        if (v.is_object())
            changedLeaves(v, def, name + ".", out);
        else
            out[name] = v;
    }
}

// A texture map's sampling keys: `wrap = "repeat", uv_scale = [u, v], uv_offset = [u, v]`.
std::string slotParams(const TextureSlot& slot) {
    return fmt::format("wrap = \"{}\", uv_scale = {}, uv_offset = {}",
                       slot.wrap == TextureWrap::Clamp ? "clamp" : "repeat", vec2Text(slot.scale),
                       vec2Text(slot.offset));
}

class Exporter {
public:
    Exporter(const std::string& tomlPath, const Scene& scene) : scene_(scene) {
        const fs::path path(tomlPath);
        folder_ = path.parent_path();
        stem_ = path.stem().string();
        assetsName_ = stem_ + "-assets";
    }

    SceneExport run(const RenderSettings& settings, const std::string& source,
                    const std::string& tomlPath) {
        scene_.validate();
        std::string toml;
        toml += fmt::format("# Exported by `lucerna export` from {}.\n", source);
        toml += fmt::format("# Meshes and textures: {}/ (docs/scene-format.md, \"Exporting\").\n",
                            assetsName_);
        toml += fmt::format("name = {}\n", tomlString(scene_.name));
        toml += fmt::format("ambient = {}\n", vec3Text(scene_.ambient));
        toml += fmt::format("background = {}\n", vec3Text(scene_.background));
        toml += fmt::format("active_camera = {}\n", scene_.activeCamera);
        writeRender(settings, toml);
        writeCameras(toml);
        writeFog(toml);
        uniqueMaterialNames();
        writeMaterials(toml);
        writeObjects(toml);
        writeLights(toml);
        writeFileAtomic(tomlPath, toml);
        result_.files.push_back(tomlPath);
        return std::move(result_);
    }

private:
    void writeRender(const RenderSettings& settings, std::string& out) {
        const nlohmann::ordered_json changed = changedSettings(settings);
        if (changed.empty()) return;
        out += "\n[render]\n";
        for (const auto& [key, v] : changed.items())
            out += fmt::format("{} = {}\n", key, jsonValueText(v, key));
    }

    void writeCameras(std::string& out) const {
        for (const Camera& c : scene_.cameras) {
            const bool perspective = c.projection == Camera::Projection::Perspective;
            out += "\n[[cameras]]\n";
            out += fmt::format("name = {}\n", tomlString(c.name));
            out += fmt::format("projection = \"{}\"\n", toString(c.projection));
            out += fmt::format("eye = {}\ntarget = {}\nup = {}\n", vec3Text(c.eye),
                               vec3Text(c.target), vec3Text(c.up));
            if (perspective)
                out += fmt::format("fov = {}\n", floatText(c.fovYDeg));
            else
                out += fmt::format("height = {}\n", floatText(c.orthoHeight));
            out += fmt::format("near = {}\nfar = {}\n", floatText(c.zNear), floatText(c.zFar));
            if (c.aperture != 0.0f) out += fmt::format("aperture = {}\n", floatText(c.aperture));
            if (c.focusDistance != 0.0f)
                out += fmt::format("focus_distance = {}\n", floatText(c.focusDistance));
        }
    }

    void writeFog(std::string& out) const {
        const Fog& f = scene_.fog;
        out += "\n[fog]\n";
        out += fmt::format("mode = \"{}\"\ndistance = \"{}\"\ncolor = {}\n", toString(f.mode),
                           toString(f.distance), vec3Text(f.color));
        out += fmt::format("start = {}\nend = {}\ndensity = {}\n", floatText(f.start),
                           floatText(f.end), floatText(f.density));
    }

    // Material names must be unique in a file: a repeated (or empty) name gets its index.
    void uniqueMaterialNames() {
        std::set<std::string> used;
        for (size_t i = 0; i < scene_.materials.size(); ++i) {
            std::string name = scene_.materials[i].name;
            if (name.empty() || used.count(name)) name = fmt::format("{} #{}", name, i);
            while (used.count(name)) name += "'";
            used.insert(name);
            materialNames_.push_back(name);
        }
    }

    // The relative path of texture `index` written for a slot that decodes 8-bit files from
    // sRGB (`srgb`) or not; written on first use.
    std::string texturePath(int index, bool srgb, const std::string& where) {
        const auto key = std::pair{index, srgb};
        if (auto it = textureFiles_.find(key); it != textureFiles_.end()) return it->second;
        const Texture& t = scene_.textures.at(size_t(index));
        const TexelImage& texels = t.image;
        if (texels.empty()) fail("{}: texture {} ('{}') is empty", where, index, t.path);
        // 8-bit texels are written as they are when the slot decodes them as they were
        // decoded; anything else as the linear floats the renderer samples.
        const bool asPng = texels.is8Bit() && (texels.colourEncoding() == Encoding::Srgb) == srgb;
        std::string name = fmt::format("texture{}-{}", index, fileSafe(loader::fileStem(t.path)));
        if (textureFiles_.count({index, !srgb})) name += srgb ? "-srgb" : "-linear";
        const std::string relative = assetsName_ + "/" + name + (asPng ? ".png" : ".pfm");
        const std::string path = assetPath(relative);
        const int w = texels.width(), h = texels.height();
        if (asPng) {
            // The texels are stored bottom row first; a PNG holds the top row first.
            std::vector<uint8_t> rgba(size_t(w) * size_t(h) * 4);
            const size_t row = size_t(w) * 4;
            for (int y = 0; y < h; ++y)
                std::copy_n(texels.rgba8() + size_t(h - 1 - y) * row, row,
                            rgba.data() + size_t(y) * row);
            writePngBytes(path, w, h, rgba, texels.colourEncoding());
        } else {
            const Image image = texels.toImage();
            for (const Vec4f& p : image.pixels())
                if (p.w != 1.0f)
                    fail(
                        "{}: texture {} ('{}') has float texels with alpha below 1, which a "
                        "scene file cannot hold exactly (PFM has no alpha channel)",
                        where, index, t.path);
            writePfm(path, image);
        }
        result_.files.push_back(path);
        textureFiles_[key] = relative;
        return relative;
    }

    void writeMaterials(std::string& out) {
        std::vector<bool> used(scene_.materials.size(), false);
        for (const Object& o : scene_.objects) used[size_t(o.material)] = true;
        for (size_t i = 0; i < scene_.materials.size(); ++i) {
            if (!used[i]) continue;  // no object refers to it: it changes nothing rendered
            const Material& m = scene_.materials[i];
            const std::string where = fmt::format("material {} ('{}')", i, m.name);
            out += "\n[[materials]]\n";
            out += fmt::format("name = {}\n", tomlString(materialNames_[i]));
            out += fmt::format("ambient = {}\ndiffuse = {}\nspecular = {}\n", vec3Text(m.ambient),
                               vec3Text(m.diffuse), vec3Text(m.specular));
            out += fmt::format("shininess = {}\nemission = {}\n", floatText(m.shininess),
                               vec3Text(m.emission));
            const std::pair<const char*, const TextureSlot*> slots[] = {
                {"diffuse_map", &m.diffuseMap},
                {"specular_map", &m.specularMap},
                {"emission_map", &m.emissionMap}};
            // One wrap, uv scale and offset for the material when its maps share them; else
            // each map as a table with its own.
            const TextureSlot* first = nullptr;
            bool shared = true;
            for (const auto& [key, slot] : slots) {
                if (!slot->present()) continue;
                if (first && (slot->wrap != first->wrap || slot->scale != first->scale ||
                              slot->offset != first->offset))
                    shared = false;
                if (!first) first = slot;
            }
            for (const auto& [key, slot] : slots) {
                if (!slot->present()) continue;
                const bool srgb = std::string_view(key) != "specular_map";
                const std::string file = tomlString(texturePath(slot->texture, srgb, where));
                if (shared)
                    out += fmt::format("{} = {}\n", key, file);
                else
                    out += fmt::format("{} = {{ file = {}, {} }}\n", key, file, slotParams(*slot));
            }
            if (m.mapping != TextureMapping::Uv) {
                constexpr const char* kMappings[] = {"uv", "planar", "cylindrical", "spherical",
                                                     "box"};
                out += fmt::format("mapping = \"{}\"\n", kMappings[int(m.mapping)]);
            }
            if (first && shared)
                out += fmt::format("wrap = \"{}\"\nuv_scale = {}\nuv_offset = {}\n",
                                   first->wrap == TextureWrap::Clamp ? "clamp" : "repeat",
                                   vec2Text(first->scale), vec2Text(first->offset));
            out += fmt::format("reflectivity = {}\nopacity = {}\nior = {}\ndouble_sided = {}\n",
                               floatText(m.reflectivity), floatText(m.opacity), floatText(m.ior),
                               m.doubleSided ? "true" : "false");
        }
    }

    // The relative path of mesh `index`'s OBJ file, written on first use.
    std::string meshPath(int index) {
        if (auto it = meshFiles_.find(index); it != meshFiles_.end()) return it->second;
        const Mesh& mesh = scene_.meshes.at(size_t(index));
        const std::string relative =
            fmt::format("{}/mesh{}-{}.obj", assetsName_, index, fileSafe(mesh.name));
        if (!mesh.tangents.empty())
            result_.warnings.push_back(fmt::format(
                "mesh {} ('{}'): its tangents are not written (OBJ has none; the renderer does "
                "not read them)",
                index, mesh.name));
        const std::string path = assetPath(relative);
        writeFileAtomic(path, meshToObj(mesh));
        result_.files.push_back(path);
        meshFiles_[index] = relative;
        return relative;
    }

    void writeObjects(std::string& out) {
        for (const Object& o : scene_.objects) {
            out += "\n[[objects]]\n";
            out += fmt::format("name = {}\n", tomlString(o.name));
            out += fmt::format("mesh = {}\n", tomlString(meshPath(o.mesh)));
            out +=
                fmt::format("material = {}\n", tomlString(materialNames_.at(size_t(o.material))));
            const Mat4f& m = o.worldFromObject;
            out += "matrix = [";
            for (int r = 0; r < 4; ++r)
                out += fmt::format("{}{}, {}, {}, {}{}", r ? "          " : "",
                                   floatText(m.m[r][0]), floatText(m.m[r][1]), floatText(m.m[r][2]),
                                   floatText(m.m[r][3]), r < 3 ? ",\n" : "]\n");
        }
    }

    static void writeAttenuation(const Attenuation& a, std::string& out) {
        out += fmt::format("attenuation = \"{}\"\n", toString(a.model));
        if (a.model == Attenuation::Model::Polynomial)
            out += fmt::format("constant = {}\nlinear = {}\nquadratic = {}\n",
                               floatText(a.constant), floatText(a.linear), floatText(a.quadratic));
        if (a.finiteRange()) out += fmt::format("range = {}\n", floatText(a.range));
    }

    void writeLights(std::string& out) const {
        for (const Light& l : scene_.lights) {
            out += "\n[[lights]]\n";
            out += fmt::format("name = {}\ntype = \"{}\"\n", tomlString(l.name),
                               toString(lightTypeOf(l.shape)));
            out += fmt::format("ambient = {}\ndiffuse = {}\nspecular = {}\n", vec3Text(l.ambient),
                               vec3Text(l.diffuse), vec3Text(l.specular));
            out += fmt::format("intensity = {}\ncast_shadows = {}\n", floatText(l.intensity),
                               l.castsShadows ? "true" : "false");
            if (const auto* d = std::get_if<DirectionalLight>(&l.shape)) {
                out += fmt::format("direction = {}\n", vec3Text(d->direction));
            } else if (const auto* p = std::get_if<PointLight>(&l.shape)) {
                out += fmt::format("position = {}\n", vec3Text(p->position));
                writeAttenuation(l.attenuation, out);
            } else if (const auto* s = std::get_if<SpotLight>(&l.shape)) {
                out +=
                    fmt::format("position = {}\ndirection = {}\ncone = \"{}\"\n",
                                vec3Text(s->position), vec3Text(s->direction), toString(s->cone));
                if (s->cone == SpotLight::Cone::OpenGL)
                    out += fmt::format("cutoff = {}\nexponent = {}\n", floatText(s->cutoffDeg),
                                       floatText(s->exponent));
                else
                    out += fmt::format("inner = {}\nouter = {}\n", floatText(s->innerDeg),
                                       floatText(s->outerDeg));
                writeAttenuation(l.attenuation, out);
            } else {
                const auto& a = std::get<AreaLight>(l.shape);
                out += fmt::format("shape = \"{}\"\nposition = {}\nnormal = {}\n",
                                   toString(a.shape), vec3Text(a.position), vec3Text(a.normal));
                if (a.shape == AreaLight::Shape::Disk)
                    out += fmt::format("radius = {}\n", floatText(a.radius));
                else
                    out +=
                        fmt::format("u_axis = {}\nwidth = {}\nheight = {}\n", vec3Text(a.uAxis),
                                    floatText(2.0f * a.halfWidth), floatText(2.0f * a.halfHeight));
                out += fmt::format("samples = {}\ntwo_sided = {}\n", a.samples,
                                   a.twoSided ? "true" : "false");
                writeAttenuation(l.attenuation, out);
            }
        }
    }

    // `relative` (to the TOML's folder) as a path to write, creating the assets folder.
    std::string assetPath(const std::string& relative) {
        if (!assetsMade_) {
            const fs::path dir = folder_ / assetsName_;
            std::error_code ec;
            fs::create_directories(dir, ec);
            if (ec || !fs::is_directory(dir))
                fail("{}: cannot create the folder for the meshes and textures: {}", dir.string(),
                     ec ? ec.message() : "a file of that name is in the way");
            assetsMade_ = true;
        }
        return (folder_ / relative).string();
    }

    const Scene& scene_;
    fs::path folder_;
    std::string stem_, assetsName_;
    bool assetsMade_ = false;
    std::vector<std::string> materialNames_;
    std::map<std::pair<int, bool>, std::string> textureFiles_;
    std::map<int, std::string> meshFiles_;
    SceneExport result_;
};

}  // namespace

nlohmann::ordered_json changedSettings(const RenderSettings& settings) {
    const auto value = nlohmann::ordered_json::parse(settingsToJson(settings));
    const auto fallback = nlohmann::ordered_json::parse(settingsToJson(RenderSettings{}));
    nlohmann::ordered_json out = nlohmann::ordered_json::object();
    changedLeaves(value, fallback, "", out);
    return out;
}

std::string meshToObj(const Mesh& mesh) {
    fmt::memory_buffer out;
    fmt::format_to(std::back_inserter(out), "# {}: {} vertices, {} triangles\n", mesh.name,
                   mesh.vertexCount(), mesh.triangleCount());
    for (const Vec3f& p : mesh.positions)
        fmt::format_to(std::back_inserter(out), "v {} {} {}\n", floatText(p.x), floatText(p.y),
                       floatText(p.z));
    for (const Vec2f& t : mesh.uvs)
        fmt::format_to(std::back_inserter(out), "vt {} {}\n", floatText(t.x), floatText(t.y));
    for (const Vec3f& n : mesh.normals)
        fmt::format_to(std::back_inserter(out), "vn {} {} {}\n", floatText(n.x), floatText(n.y),
                       floatText(n.z));
    const bool uv = !mesh.uvs.empty(), normal = !mesh.normals.empty();
    auto corner = [&](uint32_t i) {
        const uint32_t k = i + 1;
        if (uv && normal) return fmt::format("{0}/{0}/{0}", k);
        if (uv) return fmt::format("{0}/{0}", k);
        if (normal) return fmt::format("{0}//{0}", k);
        return fmt::format("{}", k);
    };
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
        fmt::format_to(std::back_inserter(out), "f {} {} {}\n", corner(mesh.indices[t]),
                       corner(mesh.indices[t + 1]), corner(mesh.indices[t + 2]));
    return fmt::to_string(out);
}

SceneExport exportTomlScene(const std::string& tomlPath, const Scene& scene,
                            const RenderSettings& settings, const std::string& source) {
    if (loader::lowerExtension(tomlPath) != ".toml")
        fail("{}: expected a .toml file name for the exported scene", tomlPath);
    checkOutputFolder(tomlPath);
    return Exporter(tomlPath, scene).run(settings, source, tomlPath);
}

}  // namespace lucerna
