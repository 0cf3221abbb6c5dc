// Names of enum values, one idiom for every enum the front ends spell (CLI, scene files, saved
// views, the viewer): next to the enum, in its namespace, a table and one constexpr function
// found by argument-dependent lookup,
//
//     enum class ToneMap { Clamp, Reinhard, Aces };
//     inline constexpr EnumName<ToneMap> kToneMapNames[] = {
//         {ToneMap::Clamp, "clamp"}, {ToneMap::Reinhard, "reinhard"}, {ToneMap::Aces, "aces"}};
//     constexpr EnumInfo<ToneMap> enumInfo(ToneMap) { return {"tone map", kToneMapNames}; }
//
// with the table listing every value once, in the order help texts and menus show them. Then
// toString(e), parseEnum<E>(name) and enumList<E>() work for it; nothing else is written per
// enum.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "core/error.h"

namespace lucerna {

template <class E>
struct EnumName {
    E value;
    const char* name;  // lower case, words joined by '-' ("forward-plus")
};

// What an enum's values are called ("tone map") and its table.
template <class E>
struct EnumInfo {
    const char* kind;
    std::span<const EnumName<E>> names;
};

template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
    { enumInfo(e) } -> std::convertible_to<EnumInfo<E>>;
};

template <NamedEnum E>
constexpr std::span<const EnumName<E>> namesOf() {
    return enumInfo(E{}).names;
}
template <NamedEnum E>
constexpr const char* kindOf() {
    return enumInfo(E{}).kind;
}

// The value's name; "?" for a value outside the table (a cast from an integer).
template <NamedEnum E>
constexpr const char* toString(E value) {
    for (const EnumName<E>& n : namesOf<E>())
        if (n.value == value) return n.name;
    return "?";
}

// "a, b, c": every name of `names`, in table order; for a table with no enum of its own
// (enumList and parseEnum serve a NamedEnum).
template <class E>
std::string nameList(std::span<const EnumName<E>> names) {
    std::string list;
    for (const EnumName<E>& n : names) list += (list.empty() ? "" : ", ") + std::string(n.name);
    return list;
}

// The value named `name` in `names`; throws Error "unknown KIND 'x', expected one of: ...".
template <class E>
E parseName(std::span<const EnumName<E>> names, std::string_view kind, std::string_view name) {
    for (const EnumName<E>& n : names)
        if (name == n.name) return n.value;
    fail("unknown {} '{}', expected one of: {}", kind, name, nameList(names));
}

// "a, b, c": every name, in table order.
template <NamedEnum E>
std::string enumList() {
    return nameList(namesOf<E>());
}

// The value named `name`; throws Error "unknown tone map 'x', expected one of: clamp, ...".
template <NamedEnum E>
E parseEnum(std::string_view name) {
    return parseName(namesOf<E>(), kindOf<E>(), name);
}

// Whether `name` names a value of E.
template <NamedEnum E>
bool isEnumName(std::string_view name) {
    for (const EnumName<E>& n : namesOf<E>())
        if (name == n.name) return true;
    return false;
}

}  // namespace lucerna
