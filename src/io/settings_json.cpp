// Saved views as JSON (settings_json.h has the format and its contracts).
//
// Writing: one ordered_json object built field by field, in the order the header documents.
// Every float is stored as a double that converts back to exactly that float (normally the
// one nearest its shortest decimal, so 0.1f reads 0.1; readableDouble checks each); nlohmann
// prints a double in the shortest form that reads back as the same double, so a file
// reproduces the view bit for bit.
//
// Reading: one Reader per JSON object. Each accessor registers its key as valid; finish() then
// fails at the first key (in file order) that no accessor asked for, listing the valid ones.
// A missing key keeps the value already in the target (the model's default).
#include "io/settings_json.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "core/error.h"
#include "io/image_io.h"
#include "io/loader_util.h"
#include "io/settings_reader.h"

namespace lucerna {

namespace {

using Json = nlohmann::ordered_json;

constexpr int kFormatVersion = 2;
// Generated lights make views large (~600 bytes a light); this still refuses absurd input.
constexpr size_t kMaxViewBytes = size_t(256) << 20;

constexpr double kInf = std::numeric_limits<double>::infinity();
// The midpoint between FLT_MAX and 2^128: doubles below it round to a finite float (FLT_MAX's
// shortest decimal, 3.4028235e38, is above FLT_MAX but below this).
constexpr double kFloatOverflow = 0x1.ffffffp127;

// ---------------------------------------------------------------------------------------------
// Names of the enums that have no parse function elsewhere (the CLI's and the TOML format's).

template <class E>
struct Named {
    E value;
    const char* name;
};

constexpr Named<Camera::Projection> kProjectionNames[] = {
    {Camera::Projection::Perspective, "perspective"},
    {Camera::Projection::Orthographic, "orthographic"}};
enum class LightType { Directional, Point, Spot, Area };
constexpr Named<LightType> kLightTypeNames[] = {{LightType::Directional, "directional"},
                                                {LightType::Point, "point"},
                                                {LightType::Spot, "spot"},
                                                {LightType::Area, "area"}};
constexpr Named<SpotLight::Cone> kConeNames[] = {{SpotLight::Cone::OpenGL, "opengl"},
                                                 {SpotLight::Cone::Smooth, "smooth"}};
constexpr Named<AreaLight::Shape> kAreaShapeNames[] = {{AreaLight::Shape::Rectangle, "rectangle"},
                                                       {AreaLight::Shape::Disk, "disk"}};
constexpr Named<Attenuation::Model> kAttenuationNames[] = {
    {Attenuation::Model::None, "none"},
    {Attenuation::Model::InverseSquare, "inverse-square"},
    {Attenuation::Model::Polynomial, "polynomial"}};

template <class E, size_t N>
const char* nameOf(const Named<E> (&names)[N], E value) {
    for (const auto& n : names)
        if (n.value == value) return n.name;
    return "?";
}

// Throws Error "unknown WHAT 'NAME', expected one of: ..." like the settings' parse functions.
template <class E, size_t N>
E parseNamed(const Named<E> (&names)[N], const std::string& name, const char* what) {
    std::string valid;
    for (const auto& n : names) {
        if (name == n.name) return n.value;
        valid += valid.empty() ? n.name : std::string(", ") + n.name;
    }
    fail("unknown {} '{}', expected one of: {}", what, name, valid);
}

LightType lightTypeOf(const LightShape& shape) {
    switch (shape.index()) {
        case 0:
            return LightType::Directional;
        case 1:
            return LightType::Point;
        case 2:
            return LightType::Spot;
        default:
            return LightType::Area;
    }
}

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
        j["projection"] = nameOf(kProjectionNames, c.projection);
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
        j["type"] = nameOf(kLightTypeNames, lightTypeOf(l.shape));
        if (const auto* d = std::get_if<DirectionalLight>(&l.shape)) {
            j["direction"] = vec3(d->direction, at + ".direction");
        } else if (const auto* p = std::get_if<PointLight>(&l.shape)) {
            j["position"] = vec3(p->position, at + ".position");
        } else if (const auto* s = std::get_if<SpotLight>(&l.shape)) {
            j["position"] = vec3(s->position, at + ".position");
            j["direction"] = vec3(s->direction, at + ".direction");
            j["cone"] = nameOf(kConeNames, s->cone);
            j["cutoff_deg"] = number(s->cutoffDeg, at + ".cutoff_deg");
            j["exponent"] = number(s->exponent, at + ".exponent");
            j["inner_deg"] = number(s->innerDeg, at + ".inner_deg");
            j["outer_deg"] = number(s->outerDeg, at + ".outer_deg");
        } else if (const auto* a = std::get_if<AreaLight>(&l.shape)) {
            j["shape"] = nameOf(kAreaShapeNames, a->shape);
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
        a["model"] = nameOf(kAttenuationNames, att.model);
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

using loader::Range;
using loader::kAnyNumber;
using loader::kNonNegative;
using loader::kPositive;
constexpr Range kDegrees{0, 180, false, false};

// "a string \"abc\"", "an integer (3)", "an array of 2 elements", ... for "got ..." messages.
std::string describe(const Json& v) {
    auto shortDump = [&] {
        std::string s = v.dump();
        if (s.size() > 40) s = s.substr(0, 37) + "...";
        return s;
    };
    switch (v.type()) {
        case Json::value_t::null:
            return "null";
        case Json::value_t::boolean:
            return fmt::format("a boolean ({})", shortDump());
        case Json::value_t::string:
            return fmt::format("a string {}", shortDump());
        case Json::value_t::number_integer:
        case Json::value_t::number_unsigned:
            return fmt::format("an integer ({})", shortDump());
        case Json::value_t::number_float:
            return fmt::format("a number ({})", shortDump());
        case Json::value_t::object:
            return "an object";
        case Json::value_t::array:
            return fmt::format("an array of {} element{}", v.size(), v.size() == 1 ? "" : "s");
        default:
            return "an invalid value";
    }
}

class Reader {
public:
    Reader(const std::string& file, const Json& object, std::string path)
        : file_(&file), object_(&object), path_(std::move(path)) {}

    const std::string& file() const { return *file_; }
    const std::string& path() const { return path_; }
    std::string field(std::string_view key) const {
        return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
    }

    bool present(std::string_view key) const { return object_->contains(std::string(key)); }
    // The value at `key`, registering the key as valid; null when absent.
    const Json* get(std::string_view key) {
        known_.emplace_back(key);
        const auto it = object_->find(std::string(key));
        return it == object_->end() ? nullptr : &*it;
    }

    [[noreturn]] void failField(const std::string& fieldName, const std::string& message) const {
        fail("{}: {}: {}", *file_, fieldName, message);
    }
    [[noreturn]] void failKey(std::string_view key, const std::string& message) const {
        failField(field(key), message);
    }
    [[noreturn]] void failHere(const std::string& message) const {
        failField(path_.empty() ? "top level" : path_, message);
    }

    // A finite number within `range` that fits a float, as that float.
    float toFloat(const Json& v, const std::string& fieldName, Range range) const {
        if (!v.is_number())
            failField(fieldName, fmt::format("expected {}, got {}", range.describe(), describe(v)));
        const double d = v.get<double>();
        if (!std::isfinite(d))
            failField(fieldName, fmt::format("expected {}, got {}", range.describe(), d));
        if (std::abs(d) >= kFloatOverflow)
            failField(fieldName, fmt::format("expected {} that fits a 32-bit float, got {}",
                                             range.describe(), d));
        const float f = float(d);
        if (!range.contains(double(f)))  // the value kept is the float
            failField(fieldName, fmt::format("expected {}, got {}", range.describe(), d));
        return f;
    }

    void number(std::string_view key, float& out, Range range = kAnyNumber) {
        if (const Json* v = get(key)) out = toFloat(*v, field(key), range);
    }
    // null: +infinity; otherwise a number within `range`.
    void numberOrInfinity(std::string_view key, float& out, Range range) {
        const Json* v = get(key);
        if (!v) return;
        if (v->is_null()) {
            out = std::numeric_limits<float>::infinity();
            return;
        }
        if (!v->is_number())
            failKey(key, fmt::format("expected {} or null (infinite), got {}", range.describe(),
                                     describe(*v)));
        out = toFloat(*v, field(key), range);
    }

    void integer(std::string_view key, int& out, int lo, int hi) {
        const Json* v = get(key);
        if (!v) return;
        const std::string expected = hi == std::numeric_limits<int>::max()
                                         ? fmt::format("an integer >= {}", lo)
                                         : fmt::format("an integer in [{}, {}]", lo, hi);
        if (!v->is_number_integer())
            failKey(key, fmt::format("expected {}, got {}", expected, describe(*v)));
        bool inRange = false;
        if (v->is_number_unsigned()) {  // nlohmann's type for every integer >= 0
            const uint64_t u = v->get<uint64_t>();
            inRange = hi >= 0 && u <= uint64_t(hi) && int64_t(u) >= lo;
        } else {
            const int64_t i = v->get<int64_t>();
            inRange = i >= lo && i <= hi;
        }
        if (!inRange) failKey(key, fmt::format("expected {}, got {}", expected, v->dump()));
        out = int(v->get<int64_t>());
    }

    void boolean(std::string_view key, bool& out) {
        const Json* v = get(key);
        if (!v) return;
        if (!v->is_boolean())
            failKey(key, fmt::format("expected a boolean (true or false), got {}", describe(*v)));
        out = v->get<bool>();
    }

    void string(std::string_view key, std::string& out) {
        const Json* v = get(key);
        if (!v) return;
        if (!v->is_string()) failKey(key, fmt::format("expected a string, got {}", describe(*v)));
        out = v->get<std::string>();
    }

    // Exactly 3 numbers, each within `range`.
    Vec3f toVec3(const Json& v, const std::string& fieldName, Range range) const {
        if (!v.is_array() || v.size() != 3)
            failField(fieldName,
                      fmt::format("expected an array of 3 numbers [x, y, z], got {}", describe(v)));
        return {toFloat(v[0], fieldName + "[0]", range), toFloat(v[1], fieldName + "[1]", range),
                toFloat(v[2], fieldName + "[2]", range)};
    }
    void vec3(std::string_view key, Vec3f& out, Range range = kAnyNumber) {
        if (const Json* v = get(key)) out = toVec3(*v, field(key), range);
    }
    // A non-zero vector, kept as written (not normalised: the view reproduces what it holds).
    void direction(std::string_view key, Vec3f& out) {
        const Json* v = get(key);
        if (!v) return;
        const Vec3f d = toVec3(*v, field(key), kAnyNumber);
        if (!(dot(d, d) > 0)) failKey(key, "expected a non-zero direction vector, got [0, 0, 0]");
        out = d;
    }
    void color(std::string_view key, Color3f& out) {
        if (const Json* v = get(key)) out = toVec3(*v, field(key), kNonNegative);
    }

    // A name parsed by `parse` (a function of std::string that throws Error listing the valid
    // names); `what` names the kind for a value that is not a string.
    template <class E, class Parse>
    void choice(std::string_view key, E& out, Parse parse, std::string_view what) {
        const Json* v = get(key);
        if (!v) return;
        if (!v->is_string())
            failKey(key,
                    fmt::format("expected a string naming the {}, got {}", what, describe(*v)));
        try {
            out = parse(v->get<std::string>());
        } catch (const Error& e) {
            failKey(key, e.what());
        }
    }

    // A nested object's reader, or nothing when the key is absent.
    std::optional<Reader> object(std::string_view key) {
        const Json* v = get(key);
        if (!v) return std::nullopt;
        if (!v->is_object()) failKey(key, fmt::format("expected an object, got {}", describe(*v)));
        return Reader(*file_, *v, field(key));
    }

    // The interface of loader::readSettings (settings_reader.h): the value at `key` when
    // present, checked like the accessors above.
    bool isNull(std::string_view key) {
        const Json* v = get(key);
        return v && v->is_null();
    }
    std::optional<int64_t> integer(std::string_view key, int64_t lo, int64_t hi) {
        if (!present(key)) return (void)get(key), std::nullopt;
        int value = 0;
        integer(key, value, int(lo), int(hi));
        return value;
    }
    std::optional<float> number(std::string_view key, Range range) {
        if (!present(key)) return (void)get(key), std::nullopt;
        float value = 0;
        number(key, value, range);
        return value;
    }
    std::optional<bool> boolean(std::string_view key) {
        if (!present(key)) return (void)get(key), std::nullopt;
        bool value = false;
        boolean(key, value);
        return value;
    }
    template <NamedEnum E>
    std::optional<E> named(std::string_view key) {
        if (!present(key)) return (void)get(key), std::nullopt;
        E value{};
        choice(key, value, parseEnum<E>, enumKind(E{}));
        return value;
    }
    std::optional<Color3f> color(std::string_view key) {
        if (!present(key)) return (void)get(key), std::nullopt;
        Color3f value;
        color(key, value);
        return value;
    }
    std::optional<Reader> child(std::string_view key) { return object(key); }

    // Fails at the first key, in file order, that no accessor registered; `what` says where
    // ("in settings", "for a spot light").
    void finish(std::string_view what) const {
        for (auto it = object_->begin(); it != object_->end(); ++it) {
            const std::string& key = it.key();
            if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
            std::vector<std::string> valid;
            for (const std::string& k : known_)
                if (std::find(valid.begin(), valid.end(), k) == valid.end()) valid.push_back(k);
            failKey(key, fmt::format("unknown key {}, expected one of: {}", what,
                                     loader::joinNames(valid)));
        }
    }

private:
    const std::string* file_;
    const Json* object_;
    std::string path_;
    std::vector<std::string> known_;
};

void readSettingsObject(Reader& r, RenderSettings& s) {
    loader::readSettings(r, s);
    r.finish("in settings");
    try {
        s.validate();
    } catch (const Error& e) {
        fail("{}: settings: {}", r.file(), e.what());
    }
}

Camera readCamera(Reader& r) {
    Camera c;
    r.string("name", c.name);
    r.choice(
        "projection", c.projection,
        [](const std::string& n) { return parseNamed(kProjectionNames, n, "projection"); },
        "projection");
    r.vec3("eye", c.eye);
    r.vec3("target", c.target);
    r.vec3("up", c.up);
    r.number("fov_y_deg", c.fovYDeg);
    r.number("ortho_height", c.orthoHeight);
    r.number("near", c.zNear);
    r.number("far", c.zFar);
    r.finish("in camera");
    c.validate(r.file() + ": camera");
    return c;
}

Light readLight(Reader& r) {
    Light l;
    r.string("name", l.name);
    if (!r.present("type"))
        r.failHere(fmt::format("a light needs a \"type\", one of: directional, point, spot, area"));
    LightType type{};
    r.choice(
        "type", type,
        [](const std::string& n) { return parseNamed(kLightTypeNames, n, "light type"); },
        "light type");
    switch (type) {
        case LightType::Directional: {
            DirectionalLight d;
            r.direction("direction", d.direction);
            l.shape = d;
            break;
        }
        case LightType::Point: {
            PointLight p;
            r.vec3("position", p.position);
            l.shape = p;
            break;
        }
        case LightType::Spot: {
            SpotLight s;
            r.vec3("position", s.position);
            r.direction("direction", s.direction);
            r.choice(
                "cone", s.cone,
                [](const std::string& n) { return parseNamed(kConeNames, n, "spot cone"); },
                "spot cone");
            r.number("cutoff_deg", s.cutoffDeg, kDegrees);
            r.number("exponent", s.exponent, kNonNegative);
            r.number("inner_deg", s.innerDeg, kDegrees);
            r.number("outer_deg", s.outerDeg, kDegrees);
            l.shape = s;
            break;
        }
        case LightType::Area: {
            AreaLight a;
            r.choice(
                "shape", a.shape,
                [](const std::string& n) {
                    return parseNamed(kAreaShapeNames, n, "area light shape");
                },
                "area light shape");
            r.vec3("position", a.position);
            r.direction("normal", a.normal);
            r.direction("u_axis", a.uAxis);
            r.number("half_width", a.halfWidth, kPositive);
            r.number("half_height", a.halfHeight, kPositive);
            r.number("radius", a.radius, kPositive);
            r.integer("samples", a.samples, 1, 4096);
            r.boolean("two_sided", a.twoSided);
            l.shape = a;
            break;
        }
    }
    r.color("ambient", l.ambient);
    r.color("diffuse", l.diffuse);
    r.color("specular", l.specular);
    r.number("intensity", l.intensity, kNonNegative);
    if (auto a = r.object("attenuation")) {
        Attenuation& att = l.attenuation;
        a->choice(
            "model", att.model,
            [](const std::string& n) {
                return parseNamed(kAttenuationNames, n, "attenuation model");
            },
            "attenuation model");
        a->number("constant", att.constant, kNonNegative);
        a->number("linear", att.linear, kNonNegative);
        a->number("quadratic", att.quadratic, kNonNegative);
        a->numberOrInfinity("range", att.range, kPositive);
        a->finish(fmt::format("in {}", a->path()));
    }
    r.boolean("casts_shadows", l.castsShadows);
    r.finish(fmt::format("for a {} light", nameOf(kLightTypeNames, type)));
    return l;
}

Fog readFog(Reader& r) {
    Fog f;
    r.choice("mode", f.mode, parseEnum<Fog::Mode>, "fog mode");
    r.choice("distance", f.distance, parseEnum<Fog::Distance>, "fog distance");
    r.color("color", f.color);
    r.number("start", f.start, kNonNegative);
    r.number("end", f.end, kNonNegative);
    r.number("density", f.density, kNonNegative);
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
        fail("{}: top level: expected a JSON object (a saved view), got {}", path, describe(doc));

    SavedView view;
    Reader top(path, doc, "");
    if (const Json* v = top.get("lucerna_view")) {
        if (!v->is_number_integer() || v->get<int64_t>() != kFormatVersion)
            top.failKey("lucerna_view", fmt::format("expected format version {}, got {}",
                                                    kFormatVersion, describe(*v)));
    }
    top.string("scene", view.scene);
    if (view.scene.empty())
        top.failKey("scene", "expected the scene to load (a file or builtin:NAME), got \"\"");
    if (auto s = top.object("settings")) {
        readSettingsObject(*s, view.settings);
    } else {
        try {
            view.settings.validate();
        } catch (const Error& e) {
            fail("{}: settings: {}", path, e.what());
        }
    }
    if (auto c = top.object("camera")) view.camera = readCamera(*c);
    if (const Json* v = top.get("lights")) {
        if (!v->is_array())
            top.failKey("lights", fmt::format("expected an array of lights, got {}", describe(*v)));
        std::vector<Light> lights;
        lights.reserve(v->size());
        for (size_t i = 0; i < v->size(); ++i) {
            const std::string at = fmt::format("lights[{}]", i);
            if (!(*v)[i].is_object())
                top.failField(at, fmt::format("expected an object, got {}", describe((*v)[i])));
            Reader r(path, (*v)[i], at);
            lights.push_back(readLight(r));
        }
        view.lights = std::move(lights);
    }
    if (auto f = top.object("fog")) view.fog = readFog(*f);
    if (top.present("ambient")) {
        Color3f ambient;
        top.color("ambient", ambient);
        view.ambient = ambient;
    }
    top.finish("at the top level");
    return view;
}

SavedView loadSavedView(const std::string& path) {
    return parseSavedViewJson(loader::readWholeFile(path, kMaxViewBytes), path);
}

void saveSavedView(const std::string& path, const SavedView& view) {
    std::string text;
    try {
        text = savedViewToJson(view) + "\n";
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
