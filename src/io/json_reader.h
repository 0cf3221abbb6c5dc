// JSON objects (nlohmann::ordered_json, so that keys keep their file order) read through
// FieldReader (field_reader.h); private to io. A parsed JSON value keeps no position, so errors
// name the file and the field path only; values are described with a short excerpt ("a string
// \"abc\"", "an integer (3)"). A colour is always an array of 3 numbers.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/field_reader.h"

namespace lucerna::loader {

using OrderedJson = nlohmann::ordered_json;

// "a string \"abc\"", "an integer (3)", "an array of 2 elements", ... for "got ..." messages.
inline std::string describeJson(const OrderedJson& v) {
    auto shortDump = [&] {
        std::string s = v.dump();
        if (s.size() > 40) s = s.substr(0, 37) + "...";
        return s;
    };
    switch (v.type()) {
        case OrderedJson::value_t::null:
            return "null";
        case OrderedJson::value_t::boolean:
            return fmt::format("a boolean ({})", shortDump());
        case OrderedJson::value_t::string:
            return fmt::format("a string {}", shortDump());
        case OrderedJson::value_t::number_integer:
        case OrderedJson::value_t::number_unsigned:
            return fmt::format("an integer ({})", shortDump());
        case OrderedJson::value_t::number_float:
            return fmt::format("a number ({})", shortDump());
        case OrderedJson::value_t::object:
            return "an object";
        case OrderedJson::value_t::array:
            return fmt::format("an array of {} element{}", v.size(), v.size() == 1 ? "" : "s");
        default:
            return "an invalid value";
    }
}

struct JsonFormat {
    using Node = OrderedJson;
    using Table = OrderedJson;
    static constexpr const char* kTable = "an object";
    static constexpr bool kGreyColour = false;

    static const Node* find(const Table& object, std::string_view key) {
        const auto it = object.find(std::string(key));
        return it == object.end() ? nullptr : &*it;
    }
    static std::vector<std::string_view> keys(const Table& object) {
        std::vector<std::string_view> names;
        for (auto it = object.begin(); it != object.end(); ++it) names.push_back(it.key());
        return names;
    }
    static std::string where(const std::string& file, const Node&) { return file; }
    static std::string whereKey(const std::string& file, const Table&, std::string_view) {
        return file;
    }
    static std::string describe(const Node& v) { return describeJson(v); }
    static std::string arrayOfTables(std::string_view key) {
        return fmt::format("an array of {}", key);
    }

    static std::optional<double> number(const Node& v) {
        return v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt;
    }
    static bool isInteger(const Node& v) { return v.is_number_integer(); }
    // nlohmann keeps every integer >= 0 as unsigned; one beyond int64 has no int64.
    static std::optional<int64_t> int64(const Node& v) {
        if (v.is_number_unsigned() &&
            v.get<uint64_t>() > uint64_t(std::numeric_limits<int64_t>::max()))
            return std::nullopt;
        return v.get<int64_t>();
    }
    static std::optional<bool> boolean(const Node& v) {
        return v.is_boolean() ? std::optional<bool>(v.get<bool>()) : std::nullopt;
    }
    static const std::string* string(const Node& v) { return v.get_ptr<const std::string*>(); }
    static std::optional<size_t> arraySize(const Node& v) {
        return v.is_array() ? std::optional<size_t>(v.size()) : std::nullopt;
    }
    static const Node& element(const Node& v, size_t i) { return v[i]; }
    static const Table* table(const Node& v) { return v.is_object() ? &v : nullptr; }
    static bool isNull(const Node& v) { return v.is_null(); }
};

using JsonReader = FieldReader<JsonFormat>;

}  // namespace lucerna::loader
