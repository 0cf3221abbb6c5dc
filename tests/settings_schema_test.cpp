// The settings schema (scene/settings_schema.h) against every front end: for each setting, a
// value other than the default goes through the CLI option, the scene file's [render] table and
// the saved view's JSON and comes back the same; every enum value of every setting is in the
// CLI's --help; keys and flags are unique; validate() refuses each range's outside.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "io/scene_loader.h"
#include "io/settings_json.h"
#include "scene/settings_schema.h"
#include "settings_options.h"
#include "support/test_util.h"

using namespace lucerna;
using ::testing::HasSubstr;

namespace {

// One non-default value of a setting, in the three spellings.
struct Sample {
    std::string key;
    RenderSettings settings;       // the defaults with this one value changed
    std::string toml;              // the value as TOML
    std::vector<std::string> cli;  // the arguments that set it
};

bool valid(const RenderSettings& s) {
    try {
        s.validate();
        return true;
    } catch (const Error&) {
        return false;
    }
}

std::string text(float v) {
    return fmt::format("{}", v);
}

// Every setting as "key=value", floats exact (hexadecimal): a comparison that does not go
// through any front end's own code.
template <class T>
std::string valueText(const T& v) {
    if constexpr (IsOptional<T>::value) {
        return v ? valueText(*v) : "unset";
    } else if constexpr (std::is_same_v<T, float>) {
        return fmt::format("{:a}", v);
    } else if constexpr (std::is_same_v<T, Color3f>) {
        return fmt::format("{:a},{:a},{:a}", v.x, v.y, v.z);
    } else if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, int>) {
        return fmt::format("{}", v);
    } else {
        return toString(v);
    }
}
std::vector<std::string> describe(const RenderSettings& s) {
    std::vector<std::string> out;
    visitSettings(s, [&](const SettingSpec& spec, const auto& v) {
        out.push_back(std::string(spec.key) + "=" + valueText(v));
    });
    return out;
}

// Every value worth trying for one setting: each enum value, both booleans, numbers near the
// default and in the middle of the range; those validate() accepts with the other defaults.
template <class T>
std::vector<std::pair<T, std::pair<std::string, std::string>>> candidates(const SettingSpec& spec,
                                                                          const T& def) {
    std::vector<std::pair<T, std::pair<std::string, std::string>>> out;  // value, (toml, cli)
    if constexpr (IsOptional<T>::value) {
        using V = typename T::value_type;
        for (auto& [v, t] : candidates<V>(spec, def ? *def : V{})) out.push_back({T(v), t});
    } else if constexpr (std::is_same_v<T, bool>) {
        out.push_back({!def, {!def ? "true" : "false", ""}});
    } else if constexpr (std::is_same_v<T, int>) {
        const double mid = std::floor((spec.range.lo + std::min(spec.range.hi, 1e6)) / 2);
        for (double v : {double(def) + 2, double(def) - 2, mid, mid + 1})
            if (spec.range.contains(v) && int(v) != def)
                out.push_back({int(v), {fmt::format("{}", int(v)), fmt::format("{}", int(v))}});
    } else if constexpr (std::is_same_v<T, float>) {
        for (float v : {def + 0.25f, def - 0.25f})
            if (spec.range.contains(double(v))) out.push_back({v, {text(v), text(v)}});
    } else if constexpr (std::is_same_v<T, Color3f>) {
        out.push_back({Color3f{0.25f, 0.5f, 0.75f}, {"[0.25, 0.5, 0.75]", "0.25,0.5,0.75"}});
    } else {
        for (const EnumName<T>& n : namesOf<T>())
            if (n.value != def)
                out.push_back({n.value, {fmt::format("\"{}\"", n.name), std::string(n.name)}});
    }
    return out;
}

std::vector<Sample> samples() {
    std::vector<Sample> out;
    const RenderSettings defaults;
    visitSettings(defaults, [&](const SettingSpec& spec, const auto& def) {
        using T = std::decay_t<decltype(def)>;
        for (const auto& [value, spelled] : candidates<T>(spec, def)) {
            Sample s;
            s.key = spec.key;
            s.settings = defaults;
            visitSettings(s.settings, [&](const SettingSpec& other, auto& member) {
                if constexpr (std::is_same_v<std::decay_t<decltype(member)>, T>)
                    if (std::string_view(other.key) == spec.key) member = value;
            });
            if (!valid(s.settings)) continue;
            s.toml = spelled.first;
            if constexpr (std::is_same_v<T, bool>)
                s.cli = {value           ? std::string(spec.flag)
                         : spec.negation ? std::string(spec.negation)
                                         : "--no-" + std::string(spec.flag).substr(2)};
            else
                s.cli = {spec.flag, spelled.second};
            out.push_back(std::move(s));
        }
    });
    return out;
}

RenderSettings fromCli(const std::vector<std::string>& args) {
    CLI::App app;
    cli::SettingsOptions options;
    options.add(&app);
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 parses from the back
    app.parse(reversed);
    RenderSettings s;
    options.applyTo(s);
    return s;
}

}  // namespace

TEST(SettingsSchema, KeysAndFlagsAreUnique) {
    std::set<std::string> keys, flags;
    const RenderSettings defaults;
    visitSettings(defaults, [&](const SettingSpec& spec, const auto&) {
        EXPECT_TRUE(keys.insert(spec.key).second) << spec.key;
        EXPECT_TRUE(flags.insert(spec.flag).second) << spec.flag;
        EXPECT_TRUE(std::string_view(spec.flag).starts_with("--")) << spec.flag;
        EXPECT_FALSE(std::string_view(spec.help).empty()) << spec.key;
        for (char c : std::string_view(spec.key))
            EXPECT_TRUE((c >= 'a' && c <= 'z') || c == '_' || c == '.') << spec.key;
    });
    EXPECT_EQ(int(keys.size()), settingCount());
    EXPECT_GE(settingCount(), 38);
}

TEST(SettingsSchema, DefaultsAreValid) {
    RenderSettings{}.validate();
}

TEST(SettingsSchema, EveryValueRoundTripsThroughCliTomlAndJson) {
    const std::vector<Sample> all = samples();
    std::set<std::string> covered;
    for (const Sample& s : all) {
        covered.insert(s.key);
        const std::vector<std::string> expected = describe(s.settings);
        SCOPED_TRACE(s.key + " = " + s.toml);
        // Command line.
        EXPECT_EQ(describe(fromCli(s.cli)), expected);
        // Scene file: the key in [render] (a dotted key for a group's setting).
        const LoadedScene loaded =
            parseTomlScene("[render]\n" + s.key + " = " + s.toml + "\n[[cameras]]\n", "s.toml");
        EXPECT_EQ(describe(loaded.settings), expected);
        // Saved view: written and read back.
        SavedView view;
        view.settings = s.settings;
        const SavedView back = parseSavedViewJson(savedViewToJson(view), "v.json");
        EXPECT_EQ(describe(back.settings), expected);
    }
    // Every setting had at least one value to try (each enum value, where valid alone).
    EXPECT_EQ(int(covered.size()), settingCount());
    EXPECT_GT(all.size(), 85u);
}

TEST(SettingsSchema, HelpListsEveryEnumValue) {
    CLI::App app;
    cli::SettingsOptions options;
    options.add(&app);
    const std::string help = app.help();
    const RenderSettings defaults;
    visitSettings(defaults, [&](const SettingSpec& spec, const auto& value) {
        using T = std::decay_t<decltype(value)>;
        using V =
            typename std::conditional_t<IsOptional<T>::value, T, std::optional<T>>::value_type;
        EXPECT_THAT(help, HasSubstr(spec.flag));
        if constexpr (NamedEnum<V>) {
            for (const EnumName<V>& n : namesOf<V>()) {
                EXPECT_THAT(help, HasSubstr(n.name)) << spec.flag;
            }
        }
    });
}

TEST(SettingsSchema, OutOfRangeValuesAreRefusedEverywhere) {
    const RenderSettings defaults;
    visitSettings(defaults, [&](const SettingSpec& spec, const auto& value) {
        using T = std::decay_t<decltype(value)>;
        if constexpr (std::is_same_v<T, int> || std::is_same_v<T, float>) {
            const double outside = spec.range.lo > -1e30 ? spec.range.lo - 1 : spec.range.hi + 1;
            if (!std::isfinite(outside) || std::abs(outside) > 1e9) return;
            const std::string spelled = std::is_same_v<T, int> ? fmt::format("{}", int64_t(outside))
                                                               : fmt::format("{}", outside);
            SCOPED_TRACE(std::string(spec.key) + " = " + spelled);
            EXPECT_THROW(fromCli({spec.flag, spelled}), CLI::ValidationError);
            EXPECT_THAT(test::errorOf([&] {
                            parseTomlScene("[render]\n" + std::string(spec.key) + " = " + spelled +
                                               "\n[[cameras]]\n",
                                           "s.toml");
                        }),
                        HasSubstr(std::string("render.") + spec.key));
            RenderSettings s = defaults;
            visitSettings(s, [&](const SettingSpec& other, auto& member) {
                if constexpr (std::is_same_v<std::decay_t<decltype(member)>, T>)
                    if (std::string_view(other.key) == spec.key) member = T(outside);
            });
            EXPECT_THAT(test::errorOf([&] { s.validate(); }), HasSubstr(spec.flag));
        }
    });
}
