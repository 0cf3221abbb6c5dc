// Reads the render settings (scene/settings_schema.h) from a scene file's [render] table or a
// saved view's "settings" object: one function for both formats, over a loader::FieldReader
// (field_reader.h: TomlReader, JsonReader), of which it uses these members, each registering
// its key as valid:
//   std::optional<int64_t> integer(key, lo, hi)      whole numbers in [lo, hi]
//   std::optional<float> number(key, Range)          finite, within the range, fits a float
//   std::optional<bool> boolean(key)
//   std::optional<E> named<E>(key)                   a NamedEnum's value by name
//   std::optional<Color3f> color(key)                non-negative channels
//   bool present(key)                                does not register the key
//   bool isNull(key)                                 JSON null ("unset": the scene's value)
//   std::optional<Reader> child(key)                 a nested table or object
//   [[noreturn]] failKey(key, message), finish(what), path()
// Errors name the file, the position where the format has one, the field's path and what was
// expected. A missing key keeps the value already in `settings`. readFog reads the fog's
// fields the same way, for both formats.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/error.h"
#include "scene/fog.h"
#include "scene/settings_schema.h"

namespace lucerna::loader {

template <class Reader, class T>
void readSetting(Reader& r, std::string_view key, const SettingSpec& spec, T& value) {
    if constexpr (IsOptional<T>::value) {
        if (r.isNull(key)) {
            value.reset();
            return;
        }
        typename T::value_type inner{};
        bool present = false;
        if constexpr (std::is_same_v<typename T::value_type, Color3f>) {
            if (auto c = r.color(key)) inner = *c, present = true;
        } else {
            if (value) inner = *value;
            readSetting(r, key, spec, inner);
            present = r.present(key);
        }
        if (present) value = inner;
    } else if constexpr (std::is_same_v<T, bool>) {
        if (auto v = r.boolean(key)) value = *v;
    } else if constexpr (std::is_same_v<T, int>) {
        if (auto v = r.integer(key, int64_t(spec.range.lo), int64_t(spec.range.hi)))
            value = int(*v);
    } else if constexpr (std::is_same_v<T, float>) {
        if (auto v = r.number(key, spec.range)) value = *v;
    } else if constexpr (std::is_same_v<T, Color3f>) {
        if (auto v = r.color(key)) value = *v;
    } else {
        static_assert(NamedEnum<T>, "a setting is a number, a boolean, a colour or a named enum");
        if (auto v = r.template named<T>(key)) value = *v;
    }
}

// Reads every setting `top` holds; each group's table or object is finished (unknown keys
// refused) here, `top` itself by the caller, who knows its other keys.
template <class Reader>
void readSettings(Reader& top, RenderSettings& settings) {
    std::vector<std::pair<std::string, std::optional<Reader>>> groups;
    auto readerFor = [&](std::string_view group) -> Reader* {
        if (group.empty()) return &top;
        for (auto& [name, reader] : groups)
            if (name == group) return reader ? &*reader : nullptr;
        groups.emplace_back(std::string(group), top.child(group));
        return groups.back().second ? &*groups.back().second : nullptr;
    };
    visitSettings(settings, [&](const SettingSpec& spec, auto& value) {
        if (Reader* r = readerFor(spec.group())) readSetting(*r, spec.name(), spec, value);
    });
    for (auto& [name, reader] : groups)
        if (reader) reader->finish("in " + reader->path());
}

// The fog's fields, named alike in a scene's [fog] table and a saved view's "fog" object; the
// caller finishes the table.
template <class Reader>
void readFog(Reader& r, Fog& f) {
    f.mode = r.template named<Fog::Mode>("mode").value_or(f.mode);
    f.distance = r.template named<Fog::Distance>("distance").value_or(f.distance);
    f.color = r.color("color").value_or(f.color);
    f.start = r.number("start", f.start, kNonNegative);
    f.end = r.number("end", f.end, kNonNegative);
    f.density = r.number("density", f.density, kNonNegative);
}

}  // namespace lucerna::loader
