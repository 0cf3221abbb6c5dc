// `lucerna export` and `lucerna info SCENE` (scene_commands.h). The summary is built once as
// JSON; the text form prints the same fields, one line per element.
#include "scene_commands.h"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <variant>

#include "core/error.h"
#include "io/scene_writer.h"

namespace lucerna::cli {

namespace {

using Json = nlohmann::ordered_json;

// A float as the double nearest its shortest decimal, so that JSON and text show 0.1, not
// 0.10000000149011612.
Json num(float f) {
    if (!std::isfinite(f)) return f > 0 ? Json("inf") : Json(nullptr);
    return std::strtod(floatText(f).c_str(), nullptr);
}
Json vec(Vec3f v) {
    return Json::array({num(v.x), num(v.y), num(v.z)});
}
Json vec(Vec2f v) {
    return Json::array({num(v.x), num(v.y)});
}

Json slotJson(const TextureSlot& s) {
    Json j;
    j["texture"] = s.texture;
    j["wrap"] = s.wrap == TextureWrap::Clamp ? "clamp" : "repeat";
    j["uv_scale"] = vec(s.scale);
    j["uv_offset"] = vec(s.offset);
    return j;
}

Json materialJson(const Material& m) {
    constexpr const char* kMappings[] = {"uv", "planar", "cylindrical", "spherical", "box"};
    Json j;
    j["name"] = m.name;
    j["ambient"] = vec(m.ambient);
    j["diffuse"] = vec(m.diffuse);
    j["specular"] = vec(m.specular);
    j["shininess"] = num(m.shininess);
    j["emission"] = vec(m.emission);
    if (m.diffuseMap.present()) j["diffuse_map"] = slotJson(m.diffuseMap);
    if (m.specularMap.present()) j["specular_map"] = slotJson(m.specularMap);
    if (m.emissionMap.present()) j["emission_map"] = slotJson(m.emissionMap);
    j["mapping"] = kMappings[int(m.mapping)];
    j["reflectivity"] = num(m.reflectivity);
    j["opacity"] = num(m.opacity);
    j["ior"] = num(m.ior);
    j["double_sided"] = m.doubleSided;
    return j;
}

Json lightJson(const Light& l) {
    Json j;
    j["name"] = l.name;
    j["type"] = toString(lightTypeOf(l.shape));
    const Attenuation& a = l.attenuation;
    bool attenuates = true;
    if (const auto* d = std::get_if<DirectionalLight>(&l.shape)) {
        j["direction"] = vec(d->direction);
        attenuates = false;
    } else if (const auto* p = std::get_if<PointLight>(&l.shape)) {
        j["position"] = vec(p->position);
    } else if (const auto* s = std::get_if<SpotLight>(&l.shape)) {
        j["position"] = vec(s->position);
        j["direction"] = vec(s->direction);
        j["cone"] = toString(s->cone);
        if (s->cone == SpotLight::Cone::OpenGL) {
            j["cutoff"] = num(s->cutoffDeg);
            j["exponent"] = num(s->exponent);
        } else {
            j["inner"] = num(s->innerDeg);
            j["outer"] = num(s->outerDeg);
        }
    } else {
        const auto& area = std::get<AreaLight>(l.shape);
        j["shape"] = toString(area.shape);
        j["position"] = vec(area.position);
        j["normal"] = vec(area.normal);
        if (area.shape == AreaLight::Shape::Disk) {
            j["radius"] = num(area.radius);
        } else {
            j["width"] = num(2.0f * area.halfWidth);
            j["height"] = num(2.0f * area.halfHeight);
        }
        j["samples"] = area.samples;
    }
    j["color"] = vec(l.diffuse);
    if (l.specular != l.diffuse) j["specular"] = vec(l.specular);
    if (l.ambient != Color3f{0.0f}) j["ambient"] = vec(l.ambient);
    j["intensity"] = num(l.intensity);
    if (attenuates) {
        j["attenuation"] = toString(a.model);
        if (a.model == Attenuation::Model::Polynomial)
            j["coefficients"] = Json::array({num(a.constant), num(a.linear), num(a.quadratic)});
        j["range"] = a.finiteRange() ? num(a.range) : Json("inf");
    }
    j["cast_shadows"] = l.castsShadows;
    return j;
}

Json cameraJson(const Camera& c) {
    Json j;
    j["name"] = c.name;
    j["projection"] = toString(c.projection);
    j["eye"] = vec(c.eye);
    j["target"] = vec(c.target);
    j["direction"] = vec(normalize(c.target - c.eye));
    j["up"] = vec(c.up);
    if (c.projection == Camera::Projection::Perspective)
        j["fov"] = num(c.fovYDeg);
    else
        j["height"] = num(c.orthoHeight);
    j["near"] = num(c.zNear);
    j["far"] = num(c.zFar);
    return j;
}

// Text: numbers as the JSON holds them, arrays as [x, y, z], strings bare.
std::string text(const Json& v) {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_array()) {
        std::string s = "[";
        for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + text(v[i]);
        return s + "]";
    }
    return v.dump();
}

// "key value, key value" for the members of `j` after `skip` of them.
std::string fields(const Json& j, size_t skip) {
    std::string s;
    size_t i = 0;
    for (const auto& [key, v] : j.items()) {
        if (i++ < skip) continue;
        if (v.is_object()) {
            s += fmt::format("{}{} texture {}", s.empty() ? "" : ", ", key, text(v["texture"]));
            continue;
        }
        s += fmt::format("{}{} {}", s.empty() ? "" : ", ", key, text(v));
    }
    return s;
}

void printText(const Json& info) {
    fmt::print("scene: {} (name \"{}\")\n", text(info["scene"]), text(info["name"]));
    const Json& b = info["bounds"];
    if (b.is_null())
        fmt::print("bounds: empty (no objects)\n");
    else
        fmt::print("bounds: min {}, max {}, size {}\n", text(b["min"]), text(b["max"]),
                   text(b["size"]));
    const Json& c = info["counts"];
    fmt::print(
        "counts: {} objects, {} meshes, {} triangles, {} vertices (over the objects: a mesh "
        "placed twice counts twice)\n",
        text(c["objects"]), text(c["meshes"]), text(c["triangles"]), text(c["vertices"]));
    fmt::print("materials: {}\n", info["materials"].size());
    for (size_t i = 0; i < info["materials"].size(); ++i) {
        const Json& m = info["materials"][i];
        fmt::print("  {} \"{}\": {}\n", i, text(m["name"]), fields(m, 1));
    }
    fmt::print("textures: {}\n", info["textures"].size());
    for (size_t i = 0; i < info["textures"].size(); ++i) {
        const Json& t = info["textures"][i];
        fmt::print("  {} {}: {}x{}, {}, {}\n", i, text(t["path"]), text(t["width"]),
                   text(t["height"]), text(t["texels"]), text(t["encoding"]));
    }
    fmt::print("lights: {}\n", info["lights"].size());
    for (size_t i = 0; i < info["lights"].size(); ++i) {
        const Json& l = info["lights"][i];
        fmt::print("  {} {} \"{}\": {}\n", i, text(l["type"]), text(l["name"]), fields(l, 2));
    }
    fmt::print("cameras: {} (active: {})\n", info["cameras"].size(), text(info["active_camera"]));
    for (size_t i = 0; i < info["cameras"].size(); ++i) {
        const Json& cam = info["cameras"][i];
        fmt::print("  {} \"{}\": {}\n", i, text(cam["name"]), fields(cam, 1));
    }
    fmt::print("ambient: {}\nbackground: {}\n", text(info["ambient"]), text(info["background"]));
    const Json& fog = info["fog"];
    fmt::print("fog: {}\n", fields(fog, 0));
    const Json& render = info["render"];
    if (render.empty())
        fmt::print("render defaults: none (the scene sets no [render] values)\n");
    else
        fmt::print("render defaults:\n");
    for (const auto& [key, v] : render.items()) fmt::print("  {} = {}\n", key, text(v));
}

}  // namespace

Json sceneInfoJson(const LoadedScene& loaded, const std::string& source) {
    const Scene& scene = loaded.scene;
    Json j;
    j["scene"] = source;
    j["name"] = scene.name;
    const Bounds3f b = scene.bounds();
    if (b.empty()) {
        j["bounds"] = nullptr;
    } else {
        j["bounds"] = {{"min", vec(b.lo)}, {"max", vec(b.hi)}, {"size", vec(b.hi - b.lo)}};
    }
    size_t vertices = 0;
    for (const Object& o : scene.objects) vertices += scene.meshes[size_t(o.mesh)].vertexCount();
    j["counts"] = {{"objects", scene.objects.size()},     {"meshes", scene.meshes.size()},
                   {"triangles", scene.triangleCount()},  {"vertices", vertices},
                   {"materials", scene.materials.size()}, {"textures", scene.textures.size()},
                   {"lights", scene.lights.size()},       {"cameras", scene.cameras.size()}};
    j["materials"] = Json::array();
    for (const Material& m : scene.materials) j["materials"].push_back(materialJson(m));
    j["textures"] = Json::array();
    for (const Texture& t : scene.textures) {
        const bool eight = t.image.is8Bit();
        j["textures"].push_back({{"path", t.path},
                                 {"width", t.image.width()},
                                 {"height", t.image.height()},
                                 {"texels", eight ? "8-bit" : "float"},
                                 {"encoding", eight ? toString(t.image.colourEncoding())
                                                    : (t.srgb ? "srgb" : "linear")}});
    }
    j["lights"] = Json::array();
    for (const Light& l : scene.lights) j["lights"].push_back(lightJson(l));
    j["cameras"] = Json::array();
    for (const Camera& c : scene.cameras) j["cameras"].push_back(cameraJson(c));
    j["active_camera"] = scene.activeCamera;
    j["ambient"] = vec(scene.ambient);
    j["background"] = vec(scene.background);
    const Fog& f = scene.fog;
    j["fog"] = {{"mode", toString(f.mode)}, {"distance", toString(f.distance)},
                {"color", vec(f.color)},    {"start", num(f.start)},
                {"end", num(f.end)},        {"density", num(f.density)}};
    j["render"] = changedSettings(loaded.settings);
    return j;
}

int runSceneInfo(const std::string& source, bool json) {
    const LoadedScene loaded = loadScene(source);
    for (const std::string& w : loaded.warnings) fmt::print(stderr, "warning: {}\n", w);
    const Json info = sceneInfoJson(loaded, source);
    if (json)
        fmt::print("{}\n", info.dump(2));
    else
        printText(info);
    return 0;
}

int runExport(const std::string& source, const std::string& output) {
    const LoadedScene loaded = loadScene(source);
    for (const std::string& w : loaded.warnings) fmt::print(stderr, "warning: {}\n", w);
    const SceneExport written = exportTomlScene(output, loaded.scene, loaded.settings, source);
    for (const std::string& w : written.warnings) fmt::print(stderr, "warning: {}\n", w);
    fmt::print(stderr, "wrote {} and {} mesh and texture file{} beside it\n", output,
               written.files.size() - 1, written.files.size() == 2 ? "" : "s");
    return 0;
}

}  // namespace lucerna::cli
