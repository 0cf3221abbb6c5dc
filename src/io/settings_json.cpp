// Saved views as JSON (settings_json.h has the format and its contracts).
//
// Writing: one ordered_json object built field by field, in the order the header documents.
// Every float is stored as a double that converts back to exactly that float (normally the
// one nearest its shortest decimal, so 0.1f reads 0.1; readableDouble checks each); nlohmann
// prints a double in the shortest form that reads back as the same double, so a file
// reproduces the view bit for bit.
//
// Reading: one loader::JsonReader (json_reader.h) per JSON object. Each accessor registers its
// key as valid; finish() then fails at the first key (in file order) that no accessor asked
// for, listing the valid ones. A missing key keeps the value already in the target (the
// model's default).
#include "io/settings_json.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "core/error.h"
#include "io/image_io.h"
#include "io/json_reader.h"
#include "io/loader_util.h"
#include "io/settings_reader.h"

namespace lucerna {

namespace {

using Json = loader::OrderedJson;

constexpr int kFormatVersion = 2;
// Generated lights make views large (~600 bytes a light); this still refuses absurd input.
constexpr size_t kMaxViewBytes = size_t(256) << 20;

// ---------------------------------------------------------------------------------------------
// Writing.

// The double to store for `f`: the one nearest the shortest decimal that reads back as f (0.1f
// is written 0.1, not 0.10000000149011612), checked to convert back to f bit for bit; where
// the decimal → double → float double rounding would miss f, the exact double(f) instead.
double readableDouble(float f) {
    char text[64];
    const auto written = std::to_chars(text, text + sizeof text, f);
    double d = 0;
    if (written.ec == std::errc() && std::from_chars(text, written.ptr, d).ec == std::errc() &&
        std::bit_cast<uint32_t>(float(d)) == std::bit_cast<uint32_t>(f))
        return d;
    return double(f);
}

class Writer {
public:
    // A finite float as a double that converts back to it exactly; `field` names it when it
    // is not finite.
    static Json number(float v, const std::string& field) {
        if (!std::isfinite(v))
            fail("saved view: {}: cannot write {} (a view holds finite numbers only)", field, v);
        return readableDouble(v);
    }
    static Json vec3(Vec3f v, const std::string& field) {
        return Json::array(
            {number(v.x, field + "[0]"), number(v.y, field + "[1]"), number(v.z, field + "[2]")});
    }

    // Every setting of the schema; a group's settings in a nested object, an unset optional
    // as null.
    static Json settings(const RenderSettings& s) {
        Json j = Json::object();
        visitSettings(s, [&](const SettingSpec& spec, const auto& value) {
            const std::string field = std::string("settings.") + spec.key;
            Json& target = spec.group().empty() ? j : j[std::string(spec.group())];
            target[std::string(spec.name())] = setting(value, field);
        });
        return j;
    }
    template <class T>
    static Json setting(const T& v, const std::string& field) {
        if constexpr (IsOptional<T>::value) {
            return v ? setting(*v, field) : Json(nullptr);
        } else if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, int>) {
            return v;
        } else if constexpr (std::is_same_v<T, float>) {
            return number(v, field);
        } else if constexpr (std::is_same_v<T, Color3f>) {
            return vec3(v, field);
        } else {
            return toString(v);
        }
    }

    static Json camera(const Camera& c) {
        Json j = Json::object();
        j["name"] = c.name;
        j["projection"] = toString(c.projection);
        j["eye"] = vec3(c.eye, "camera.eye");
        j["target"] = vec3(c.target, "camera.target");
        j["up"] = vec3(c.up, "camera.up");
        j["fov_y_deg"] = number(c.fovYDeg, "camera.fov_y_deg");
        j["ortho_height"] = number(c.orthoHeight, "camera.ortho_height");
        j["near"] = number(c.zNear, "camera.near");
        j["far"] = number(c.zFar, "camera.far");
        return j;
    }

    static Json light(const Light& l, const std::string& at) {
        Json j = Json::object();
        j["name"] = l.name;
        j["type"] = toString(lightTypeOf(l.shape));
        if (const auto* d = std::get_if<DirectionalLight>(&l.shape)) {
            j["direction"] = vec3(d->direction, at + ".direction");
        } else if (const auto* p = std::get_if<PointLight>(&l.shape)) {
            j["position"] = vec3(p->position, at + ".position");
        } else if (const auto* s = std::get_if<SpotLight>(&l.shape)) {
            j["position"] = vec3(s->position, at + ".position");
            j["direction"] = vec3(s->direction, at + ".direction");
            j["cone"] = toString(s->cone);
            j["cutoff_deg"] = number(s->cutoffDeg, at + ".cutoff_deg");
            j["exponent"] = number(s->exponent, at + ".exponent");
            j["inner_deg"] = number(s->innerDeg, at + ".inner_deg");
            j["outer_deg"] = number(s->outerDeg, at + ".outer_deg");
        } else if (const auto* a = std::get_if<AreaLight>(&l.shape)) {
            j["shape"] = toString(a->shape);
            j["position"] = vec3(a->position, at + ".position");
            j["normal"] = vec3(a->normal, at + ".normal");
            j["u_axis"] = vec3(a->uAxis, at + ".u_axis");
            j["half_width"] = number(a->halfWidth, at + ".half_width");
            j["half_height"] = number(a->halfHeight, at + ".half_height");
            j["radius"] = number(a->radius, at + ".radius");
            j["samples"] = a->samples;
            j["two_sided"] = a->twoSided;
        }
        j["ambient"] = vec3(l.ambient, at + ".ambient");
        j["diffuse"] = vec3(l.diffuse, at + ".diffuse");
        j["specular"] = vec3(l.specular, at + ".specular");
        j["intensity"] = number(l.intensity, at + ".intensity");
        const Attenuation& att = l.attenuation;
        const std::string aat = at + ".attenuation.";
        Json a = Json::object();
        a["model"] = toString(att.model);
        a["constant"] = number(att.constant, aat + "constant");
        a["linear"] = number(att.linear, aat + "linear");
        a["quadratic"] = number(att.quadratic, aat + "quadratic");
        // +∞ (no range window) as null; −∞ and NaN are refused by number().
        a["range"] = att.range == std::numeric_limits<float>::infinity()
                         ? Json(nullptr)
                         : number(att.range, aat + "range");
        j["attenuation"] = std::move(a);
        j["casts_shadows"] = l.castsShadows;
        return j;
    }

    static Json fog(const Fog& f) {
        Json j = Json::object();
        j["mode"] = toString(f.mode);
        j["distance"] = toString(f.distance);
        j["color"] = vec3(f.color, "fog.color");
        j["start"] = number(f.start, "fog.start");
        j["end"] = number(f.end, "fog.end");
        j["density"] = number(f.density, "fog.density");
        return j;
    }
};

// Pretty text like dump(2), except that an array of numbers (or other scalars) stays on one
// line: "eye": [0.0, 1.5, 5.0]. Scalars are nlohmann's own text (shortest round-trip doubles,
// escaped strings; invalid UTF-8 in names replaced rather than thrown).
void printJson(const Json& v, int indent, std::string& out) {
    auto scalar = [](const Json& x) {
        return x.dump(-1, ' ', false, Json::error_handler_t::replace);
    };
    const std::string pad(size_t(indent) + 2, ' ');
    if (v.is_object()) {
        if (v.empty()) {
            out += "{}";
            return;
        }
        out += "{\n";
        for (auto it = v.begin(); it != v.end(); ++it) {
            if (it != v.begin()) out += ",\n";
            out += pad + scalar(Json(it.key())) + ": ";
            printJson(it.value(), indent + 2, out);
        }
        out += "\n" + std::string(size_t(indent), ' ') + "}";
    } else if (v.is_array()) {
        const bool flat =
            std::none_of(v.begin(), v.end(), [](const Json& e) { return e.is_structured(); });
        if (flat) {
            out += "[";
            for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + scalar(v[i]);
            out += "]";
            return;
        }
        out += "[\n";
        for (size_t i = 0; i < v.size(); ++i) {
            if (i) out += ",\n";
            out += pad;
            printJson(v[i], indent + 2, out);
        }
        out += "\n" + std::string(size_t(indent), ' ') + "]";
    } else {
        out += scalar(v);
    }
}

// ---------------------------------------------------------------------------------------------
// Reading.

using Reader = loader::JsonReader;
constexpr Range kDegrees{0, 180, false, false};

// null: +infinity; otherwise a number within `range`.
float numberOrInfinity(Reader& r, std::string_view key, float fallback, Range range) {
    const Json* v = r.get(key);
    if (!v) return fallback;
    if (v->is_null()) return std::numeric_limits<float>::infinity();
    if (!v->is_number())
        r.failKey(key, fmt::format("expected {} or null (infinite), got {}", range.describe(),
                                   loader::describeJson(*v)));
    return r.toNumber(*v, r.field(key), range);
}

void readSettingsObject(Reader& r, RenderSettings& s) {
    loader::readSettings(r, s);
    r.finish("in settings");
    try {
        s.validate();
    } catch (const Error& e) {
        fail("{}: settings: {}", r.file(), e.what());
    }
}

// Directions are kept as written (not normalised: the view reproduces what it holds).
Camera readCamera(Reader& r) {
    Camera c;
    c.name = r.string("name", c.name);
    c.projection = r.named<Camera::Projection>("projection").value_or(c.projection);
    c.eye = r.vec3("eye").value_or(c.eye);
    c.target = r.vec3("target").value_or(c.target);
    c.up = r.vec3("up").value_or(c.up);
    c.fovYDeg = r.number("fov_y_deg", c.fovYDeg);
    c.orthoHeight = r.number("ortho_height", c.orthoHeight);
    c.zNear = r.number("near", c.zNear);
    c.zFar = r.number("far", c.zFar);
    r.finish("in camera");
    c.validate(r.file() + ": camera");
    return c;
}

Light readLight(Reader& r) {
    Light l;
    l.name = r.string("name", l.name);
    if (!r.present("type"))
        r.failHere(fmt::format("a light needs a \"type\", one of: {}", enumList<LightType>()));
    const LightType type = *r.named<LightType>("type");
    switch (type) {
        case LightType::Directional: {
            DirectionalLight d;
            d.direction = r.direction("direction").value_or(d.direction);
            l.shape = d;
            break;
        }
        case LightType::Point: {
            PointLight p;
            p.position = r.vec3("position").value_or(p.position);
            l.shape = p;
            break;
        }
        case LightType::Spot: {
            SpotLight s;
            s.position = r.vec3("position").value_or(s.position);
            s.direction = r.direction("direction").value_or(s.direction);
            s.cone = r.named<SpotLight::Cone>("cone").value_or(s.cone);
            s.cutoffDeg = r.number("cutoff_deg", s.cutoffDeg, kDegrees);
            s.exponent = r.number("exponent", s.exponent, kNonNegative);
            s.innerDeg = r.number("inner_deg", s.innerDeg, kDegrees);
            s.outerDeg = r.number("outer_deg", s.outerDeg, kDegrees);
            // The smooth cone fades from inner to outer (as the TOML and glTF readers check).
            if (s.cone == SpotLight::Cone::Smooth && !(s.innerDeg < s.outerDeg))
                r.failKey(r.present("outer_deg") ? "outer_deg" : "inner_deg",
                          fmt::format("expected inner_deg < outer_deg for the smooth cone, got "
                                      "inner_deg {} and outer_deg {}",
                                      s.innerDeg, s.outerDeg));
            l.shape = s;
            break;
        }
        case LightType::Area: {
            AreaLight a;
            a.shape = r.named<AreaLight::Shape>("shape").value_or(a.shape);
            a.position = r.vec3("position").value_or(a.position);
            a.normal = r.direction("normal").value_or(a.normal);
            a.uAxis = r.direction("u_axis").value_or(a.uAxis);
            a.halfWidth = r.number("half_width", a.halfWidth, kPositive);
            a.halfHeight = r.number("half_height", a.halfHeight, kPositive);
            a.radius = r.number("radius", a.radius, kPositive);
            a.samples = r.integer("samples", a.samples, 1, 4096);
            a.twoSided = r.boolean("two_sided", a.twoSided);
            l.shape = a;
            break;
        }
    }
    l.ambient = r.color("ambient").value_or(l.ambient);
    l.diffuse = r.color("diffuse").value_or(l.diffuse);
    l.specular = r.color("specular").value_or(l.specular);
    l.intensity = r.number("intensity", l.intensity, kNonNegative);
    if (auto a = r.child("attenuation")) {
        Attenuation& att = l.attenuation;
        att.model = a->named<Attenuation::Model>("model").value_or(att.model);
        att.constant = a->number("constant", att.constant, kNonNegative);
        att.linear = a->number("linear", att.linear, kNonNegative);
        att.quadratic = a->number("quadratic", att.quadratic, kNonNegative);
        att.range = numberOrInfinity(*a, "range", att.range, kPositive);
        a->finish(fmt::format("in {}", a->path()));
    }
    l.castsShadows = r.boolean("casts_shadows", l.castsShadows);
    r.finish(fmt::format("for a {} light", toString(type)));
    return l;
}

Fog readFog(Reader& r) {
    Fog f;
    loader::readFog(r, f);
    r.finish("in fog");
    return f;
}

}  // namespace

std::string savedViewToJson(const SavedView& view) {
    Json j = Json::object();
    j["lucerna_view"] = kFormatVersion;
    j["scene"] = view.scene;
    j["settings"] = Writer::settings(view.settings);
    if (view.camera) j["camera"] = Writer::camera(*view.camera);
    if (view.lights) {
        Json lights = Json::array();
        for (size_t i = 0; i < view.lights->size(); ++i)
            lights.push_back(Writer::light((*view.lights)[i], fmt::format("lights[{}]", i)));
        j["lights"] = std::move(lights);
    }
    if (view.fog) j["fog"] = Writer::fog(*view.fog);
    if (view.ambient) j["ambient"] = Writer::vec3(*view.ambient, "ambient");
    std::string text;
    printJson(j, 0, text);
    return text;
}

std::string settingsToJson(const RenderSettings& settings) {
    return Writer::settings(settings).dump(-1, ' ', false, Json::error_handler_t::replace);
}

SavedView parseSavedViewJson(const std::string& text, const std::string& path) {
    Json doc;
    try {
        doc = Json::parse(text);
    } catch (const Json::parse_error& e) {
        fail("{}:{}: invalid JSON: {}", path, loader::lineColumn(text, e.byte > 0 ? e.byte - 1 : 0),
             loader::jsonErrorMessage(e));
    } catch (const Json::exception& e) {  // e.g. a number beyond double ("1e999")
        fail("{}: invalid JSON: {}", path, loader::jsonErrorMessage(e));
    }
    if (!doc.is_object())
        fail("{}: top level: expected a JSON object (a saved view), got {}", path,
             loader::describeJson(doc));

    SavedView view;
    Reader top(path, doc, "");
    if (const Json* v = top.get("lucerna_view")) {
        if (!v->is_number_integer() || v->get<int64_t>() != kFormatVersion)
            top.failKey("lucerna_view", fmt::format("expected format version {}, got {}",
                                                    kFormatVersion, loader::describeJson(*v)));
    }
    view.scene = top.string("scene", view.scene);
    if (view.scene.empty())
        top.failKey("scene", "expected the scene to load (a file or builtin:NAME), got \"\"");
    if (auto s = top.child("settings")) {
        readSettingsObject(*s, view.settings);
    } else {
        try {
            view.settings.validate();
        } catch (const Error& e) {
            fail("{}: settings: {}", path, e.what());
        }
    }
    if (auto c = top.child("camera")) view.camera = readCamera(*c);
    if (top.present("lights")) {
        std::vector<Light> lights;
        for (Reader& r : top.tables("lights")) lights.push_back(readLight(r));
        view.lights = std::move(lights);
    }
    if (auto f = top.child("fog")) view.fog = readFog(*f);
    view.ambient = top.color("ambient");
    top.finish("at the top level");
    return view;
}

namespace {

bool isSceneFile(const std::string& scene) {
    return !scene.starts_with("builtin:");
}

}  // namespace

SavedView loadSavedView(const std::string& path) {
    SavedView view = parseSavedViewJson(loader::readWholeFile(path, kMaxViewBytes), path);
    // A relative scene file is relative to the view's own folder, wherever it is read from.
    if (isSceneFile(view.scene)) view.scene = loader::resolveBeside(path, view.scene);
    return view;
}

void saveSavedView(const std::string& path, const SavedView& view) {
    std::string text;
    try {
        SavedView written = view;
        // A scene file is written relative to the view's folder (loadSavedView reads it so).
        if (isSceneFile(view.scene)) {
            namespace fs = std::filesystem;
            std::error_code error;
            const fs::path scene = fs::absolute(view.scene, error);
            const fs::path folder = fs::absolute(path, error).parent_path();
            const fs::path relative = scene.lexically_normal().lexically_relative(folder);
            if (!error && !relative.empty()) written.scene = relative.generic_string();
        }
        text = savedViewToJson(written) + "\n";
    } catch (const Error& e) {
        fail("{}: {}", path, e.what());
    }

    writeFileAtomic(path, text);  // temporary file beside it, fsync, rename
}

void applySavedView(const SavedView& view, Scene& scene, RenderSettings& settings) {
    settings = view.settings;
    if (view.camera) {
        scene.cameras.push_back(*view.camera);
        settings.camera = int(scene.cameras.size()) - 1;
    }
    if (view.lights) scene.lights = *view.lights;
    if (view.fog) scene.fog = *view.fog;
    if (view.ambient) scene.ambient = *view.ambient;
    scene.validate();
    try {
        settings.validate();
    } catch (const Error& e) {
        fail("settings: {}", e.what());
    }
    if (settings.camera < -1 || settings.camera >= int(scene.cameras.size()))
        fail("settings: camera {} is out of range for scene '{}', expected -1..{}", settings.camera,
             scene.name, int(scene.cameras.size()) - 1);
}

}  // namespace lucerna
