// One table of a scene file or a saved view, read field by field with checks (private to io):
// FieldReader<Format> holds the typed accessors once, for TOML (toml_reader.h) and JSON
// (json_reader.h), over a Format adaptor that only knows how to find a key, name a value's
// type and place a value in the file. Contracts:
// - Errors read "FILE[:LINE:COL]: FIELD.PATH: expected ..., got ..." (the position where the
//   format keeps one; FIELD.PATH dotted, with 0-based indices: lights[2].cone).
// - Each accessor registers its key as valid; finish() refuses the first key (in file order)
//   that none asked for, listing the valid ones, so that a typo is an error.
// - A missing key is std::nullopt (or the fallback): defaults are the scene model's.
// - Numbers must be finite and fit a float; the range is checked on the float kept.
// - Enum values are named by core/enum_names.h tables.
//
// A Format has these static members (Node: any value; Table: a table or object, a Node too):
//   kTable                              "a table", "an object": the nested kind, for messages
//   kGreyColour                         a colour may be one number s, read as [s, s, s]
//   find(table, key) -> const Node*     null when absent
//   keys(table) -> vector<string_view>  in file order
//   where(file, node), whereKey(file, table, key) -> string   "FILE:LINE:COL" or "FILE"
//   describe(node) -> string            "a string", "an integer (3)": for "got ..."
//   arrayOfTables(key) -> string        what an array of tables is called, for "expected ..."
//   number(node) -> optional<double>    an integer or a float
//   isInteger(node); int64(node) -> optional<int64_t>   (empty: an integer beyond int64)
//   boolean(node) -> optional<bool>; string(node) -> const std::string*
//   arraySize(node) -> optional<size_t>; element(node, i) -> const Node&
//   table(node) -> const Table*; isNull(node)
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/enum_names.h"
#include "core/error.h"
#include "core/range.h"
#include "io/loader_util.h"
#include "math/vec.h"

namespace lucerna::loader {

// The midpoint between FLT_MAX and 2^128: doubles below it round to a finite float (FLT_MAX's
// shortest decimal, 3.4028235e38, is above FLT_MAX but below this).
inline constexpr double kFloatOverflow = 0x1.ffffffp127;

template <class Format>
class FieldReader {
public:
    using Node = typename Format::Node;
    using Table = typename Format::Table;

    // `path` is the table's field path ("" at the top level, "lights[2]"); `file` must outlive
    // the reader.
    FieldReader(const std::string& file, const Table& table, std::string path)
        : file_(&file), table_(&table), path_(std::move(path)) {}

    const std::string& file() const { return *file_; }
    const std::string& path() const { return path_; }
    std::string field(std::string_view key) const {
        return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
    }
    // Where the table starts (its header, or its first key for an inline table), or the file.
    std::string where() const { return Format::where(*file_, *table_); }
    std::string where(const Node& node) const { return Format::where(*file_, node); }

    // Whether the key is there; does not register it.
    bool present(std::string_view key) const { return Format::find(*table_, key) != nullptr; }
    // Registers keys as valid without reading them (their reader comes later).
    void allow(std::initializer_list<std::string_view> keys) {
        for (std::string_view k : keys) known_.emplace_back(k);
    }
    // The value at `key`, registering the key as valid; null when absent.
    const Node* get(std::string_view key) {
        known_.emplace_back(key);
        return Format::find(*table_, key);
    }

    [[noreturn]] void failAt(const Node& node, std::string_view fieldName,
                             const std::string& message) const {
        fail("{}: {}: {}", where(node), fieldName, message);
    }
    // At the key's value when present, else at the table.
    [[noreturn]] void failKey(std::string_view key, const std::string& message) const {
        const Node* node = Format::find(*table_, key);
        fail("{}: {}: {}", node ? where(*node) : where(), field(key), message);
    }
    // At the table, naming it ("top level" for the file's).
    [[noreturn]] void failHere(const std::string& message) const {
        fail("{}: {}: {}", where(), path_.empty() ? "top level" : path_, message);
    }

    // A finite number within `range` that fits a float, as that float.
    float toNumber(const Node& node, std::string_view fieldName, Range range) const {
        const std::optional<double> d = Format::number(node);
        if (!d)
            failAt(node, fieldName,
                   fmt::format("expected {}, got {}", range.describe(), Format::describe(node)));
        if (!std::isfinite(*d))
            failAt(node, fieldName, fmt::format("expected {}, got {}", range.describe(), *d));
        if (std::abs(*d) >= kFloatOverflow)
            failAt(
                node, fieldName,
                fmt::format("expected {} that fits a 32-bit float, got {}", range.describe(), *d));
        const float f = float(*d);
        if (!range.contains(double(f)))  // the value kept is the float
            failAt(node, fieldName, fmt::format("expected {}, got {}", range.describe(), *d));
        return f;
    }
    std::optional<float> number(std::string_view key, Range range = kAnyNumber) {
        const Node* node = get(key);
        if (!node) return std::nullopt;
        return toNumber(*node, field(key), range);
    }
    float number(std::string_view key, float fallback, Range range = kAnyNumber) {
        return number(key, range).value_or(fallback);
    }

    // A whole number in [lo, hi]; hi = INT_MAX or more reads "an integer >= lo".
    std::optional<int64_t> integer(std::string_view key, int64_t lo, int64_t hi) {
        const Node* node = get(key);
        if (!node) return std::nullopt;
        const std::string expected = hi >= std::numeric_limits<int>::max()
                                         ? fmt::format("an integer >= {}", lo)
                                         : fmt::format("an integer in [{}, {}]", lo, hi);
        if (!Format::isInteger(*node))
            failAt(*node, field(key),
                   fmt::format("expected {}, got {}", expected, Format::describe(*node)));
        const std::optional<int64_t> i = Format::int64(*node);
        if (!i)
            failAt(*node, field(key),
                   fmt::format("expected {}, got {}", expected, Format::describe(*node)));
        if (*i < lo || *i > hi)
            failAt(*node, field(key), fmt::format("expected {}, got {}", expected, *i));
        return *i;
    }
    int integer(std::string_view key, int fallback, int lo, int hi) {
        return int(integer(key, int64_t(lo), int64_t(hi)).value_or(fallback));
    }

    std::optional<bool> boolean(std::string_view key) {
        const Node* node = get(key);
        if (!node) return std::nullopt;
        const std::optional<bool> b = Format::boolean(*node);
        if (!b)
            failAt(
                *node, field(key),
                fmt::format("expected a boolean (true or false), got {}", Format::describe(*node)));
        return b;
    }
    bool boolean(std::string_view key, bool fallback) { return boolean(key).value_or(fallback); }

    std::optional<std::string> string(std::string_view key) {
        const Node* node = get(key);
        if (!node) return std::nullopt;
        const std::string* s = Format::string(*node);
        if (!s)
            failAt(*node, field(key),
                   fmt::format("expected a string, got {}", Format::describe(*node)));
        return *s;
    }
    std::string string(std::string_view key, std::string fallback) {
        return string(key).value_or(std::move(fallback));
    }

    // Exactly `n` numbers, each within `range`; `shape` names the expected array in messages.
    std::vector<float> numbers(const Node& node, std::string_view fieldName, size_t n, Range range,
                               std::string_view shape) const {
        const std::optional<size_t> size = Format::arraySize(node);
        if (!size)
            failAt(node, fieldName,
                   fmt::format("expected {}, got {}", shape, Format::describe(node)));
        if (*size != n)
            failAt(node, fieldName,
                   fmt::format("expected {}, got an array of {} element{}", shape, *size,
                               *size == 1 ? "" : "s"));
        std::vector<float> values;
        for (size_t i = 0; i < n; ++i)
            values.push_back(
                toNumber(Format::element(node, i), fmt::format("{}[{}]", fieldName, i), range));
        return values;
    }
    std::optional<Vec3f> vec3(std::string_view key, Range range = kAnyNumber) {
        const Node* node = get(key);
        if (!node) return std::nullopt;
        auto v = numbers(*node, field(key), 3, range, "an array of 3 numbers [x, y, z]");
        return Vec3f{v[0], v[1], v[2]};
    }
    std::optional<Vec2f> vec2(std::string_view key, Range range = kAnyNumber) {
        const Node* node = get(key);
        if (!node) return std::nullopt;
        auto v = numbers(*node, field(key), 2, range, "an array of 2 numbers [u, v]");
        return Vec2f{v[0], v[1]};
    }
    // A vector long enough to normalise (length > 1e-20), as written.
    std::optional<Vec3f> direction(std::string_view key) {
        const std::optional<Vec3f> v = vec3(key);
        if (v && !(length(*v) > 1e-20f))
            failKey(key, "expected a non-zero direction vector, got [0, 0, 0]");
        return v;
    }
    std::optional<Vec3f> unitDirection(std::string_view key) {
        const std::optional<Vec3f> v = direction(key);
        return v ? std::optional<Vec3f>(unitVector(*v)) : std::nullopt;
    }
    // A number s (grey: [s, s, s]) or an array of 3 numbers, each in `range`; `what` names the
    // value in messages ("a scale").
    std::optional<Vec3f> scalarOrVec3(std::string_view key, Range range, std::string_view what) {
        const Node* node = get(key);
        if (!node) return std::nullopt;
        if (Format::number(*node)) return Vec3f{toNumber(*node, field(key), range)};
        if (!Format::arraySize(*node))
            failAt(*node, field(key),
                   fmt::format("expected {} as [r, g, b] or a single number, got {}", what,
                               Format::describe(*node)));
        auto v = numbers(*node, field(key), 3, range,
                         fmt::format("{} as an array of 3 numbers or a single number", what));
        return Vec3f{v[0], v[1], v[2]};
    }
    // Non-negative channels; one number for grey where the format allows it.
    std::optional<Color3f> color(std::string_view key) {
        if constexpr (Format::kGreyColour)
            return scalarOrVec3(key, kNonNegative, "a colour");
        else
            return vec3(key, kNonNegative);
    }

    // A string naming one of `names`; `kind` names the choice in messages ("texture wrap").
    template <class E>
    std::optional<E> choice(std::string_view key, std::string_view kind,
                            std::span<const EnumName<std::type_identity_t<E>>> names) {
        const Node* node = get(key);
        if (!node) return std::nullopt;
        const std::string* s = Format::string(*node);
        if (!s)
            failAt(*node, field(key),
                   fmt::format("expected a string naming the {}, one of: {}; got {}", kind,
                               nameList(names), Format::describe(*node)));
        try {
            return parseName(names, kind, *s);
        } catch (const Error& e) {
            failAt(*node, field(key), e.what());
        }
    }
    template <NamedEnum E>
    std::optional<E> named(std::string_view key) {
        return choice<E>(key, kindOf<E>(), namesOf<E>());
    }

    // JSON null ("unset"); registers the key.
    bool isNull(std::string_view key) {
        const Node* node = get(key);
        return node && Format::isNull(*node);
    }
    const Table* table(std::string_view key) {
        const Node* node = get(key);
        if (!node) return nullptr;
        const Table* t = Format::table(*node);
        if (!t)
            failAt(*node, field(key),
                   fmt::format("expected {}, got {}", Format::kTable, Format::describe(*node)));
        return t;
    }
    // A nested table's reader, or nothing when the key is absent.
    std::optional<FieldReader> child(std::string_view key) {
        const Table* t = table(key);
        if (!t) return std::nullopt;
        return FieldReader(*file_, *t, field(key));
    }
    // An array of tables, one reader per element (path "key[i]"); none when absent.
    std::vector<FieldReader> tables(std::string_view key) {
        std::vector<FieldReader> readers;
        const Node* node = get(key);
        if (!node) return readers;
        const std::optional<size_t> size = Format::arraySize(*node);
        if (!size)
            failAt(*node, field(key),
                   fmt::format("expected {}, got {}", Format::arrayOfTables(key),
                               Format::describe(*node)));
        for (size_t i = 0; i < *size; ++i) {
            const std::string name = fmt::format("{}[{}]", field(key), i);
            const Node& element = Format::element(*node, i);
            const Table* t = Format::table(element);
            if (!t)
                failAt(
                    element, name,
                    fmt::format("expected {}, got {}", Format::kTable, Format::describe(element)));
            readers.emplace_back(*file_, *t, name);
        }
        return readers;
    }

    // Fails at the first key (in file order) that no accessor registered; `what` says where
    // ("for a point light", "at the top level").
    void finish(std::string_view what) const {
        for (std::string_view key : Format::keys(*table_)) {
            if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
            std::vector<std::string> valid;
            for (const std::string& k : known_)
                if (std::find(valid.begin(), valid.end(), k) == valid.end()) valid.push_back(k);
            fail("{}: {}: unknown key {}, expected one of: {}",
                 Format::whereKey(*file_, *table_, key), field(key), what, joinNames(valid));
        }
    }

private:
    const std::string* file_;
    const Table* table_;
    std::string path_;
    std::vector<std::string> known_;
};

}  // namespace lucerna::loader
