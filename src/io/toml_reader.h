// TOML tables (toml++ 3.3) read through FieldReader (field_reader.h); private to io. Positions
// are toml++'s source regions (1-based line and column; a value's start, or a table's header),
// value types are named as TOML names them ("a float", "a table"). TOML has no null.
#pragma once

#include <toml++/toml.h>

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "io/field_reader.h"

namespace lucerna::loader {

struct TomlFormat {
    using Node = toml::node;
    using Table = toml::table;
    static constexpr const char* kTable = "a table";
    static constexpr bool kGreyColour = true;

    static const Node* find(const Table& table, std::string_view key) { return table.get(key); }
    // Keys sorted by their position (toml++ keeps a table's keys sorted by name).
    static std::vector<std::string_view> keys(const Table& table) {
        std::vector<std::tuple<uint32_t, uint32_t, std::string_view>> placed;
        for (auto&& [key, node] : table) {
            (void)node;
            placed.emplace_back(key.source().begin.line, key.source().begin.column, key.str());
        }
        std::sort(placed.begin(), placed.end());
        std::vector<std::string_view> names;
        for (const auto& p : placed) names.push_back(std::get<2>(p));
        return names;
    }
    static std::string located(const std::string& file, const toml::source_region& region) {
        if (region.begin.line == 0) return file;
        return fmt::format("{}:{}:{}", file, region.begin.line, region.begin.column);
    }
    static std::string where(const std::string& file, const Node& node) {
        return located(file, node.source());
    }
    // At the key itself, or its value where toml++ kept no position for the key.
    static std::string whereKey(const std::string& file, const Table& table, std::string_view key) {
        const auto it = table.find(key);
        if (it == table.end()) return where(file, table);
        auto&& [name, node] = *it;
        return name.source().begin.line != 0 ? located(file, name.source()) : where(file, node);
    }
    // What a value is, for messages, by toml::node_type (none, table, array, string, integer,
    // floating_point, boolean, date, time, date_time).
    static std::string describe(const Node& node) {
        constexpr const char* kNames[] = {
            "nothing", "a table",   "an array",       "a string",       "an integer",
            "a float", "a boolean", "a date or time", "a date or time", "a date or time"};
        static_assert(int(toml::node_type::date_time) == 9);
        const size_t type = size_t(node.type());
        return type < std::size(kNames) ? kNames[type] : "nothing";
    }
    static std::string arrayOfTables(std::string_view key) {
        return fmt::format("an array of tables ([[{}]])", key);
    }

    static std::optional<double> number(const Node& node) {
        if (const auto* i = node.as_integer()) return double(i->get());
        if (const auto* f = node.as_floating_point()) return f->get();
        return std::nullopt;
    }
    static bool isInteger(const Node& node) { return node.is_integer(); }
    static std::optional<int64_t> int64(const Node& node) {
        const auto* i = node.as_integer();
        return i ? std::optional<int64_t>(i->get()) : std::nullopt;
    }
    static std::optional<bool> boolean(const Node& node) {
        const auto* b = node.as_boolean();
        return b ? std::optional<bool>(b->get()) : std::nullopt;
    }
    static const std::string* string(const Node& node) {
        const auto* s = node.as_string();
        return s ? &s->get() : nullptr;
    }
    static std::optional<size_t> arraySize(const Node& node) {
        const auto* a = node.as_array();
        return a ? std::optional<size_t>(a->size()) : std::nullopt;
    }
    static const Node& element(const Node& node, size_t i) { return (*node.as_array())[i]; }
    static const Table* table(const Node& node) { return node.as_table(); }
    static bool isNull(const Node&) { return false; }
};

using TomlReader = FieldReader<TomlFormat>;

}  // namespace lucerna::loader
