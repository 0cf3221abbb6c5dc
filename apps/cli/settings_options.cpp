#include "settings_options.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>

#include "core/error.h"
#include "core/memory_budget.h"
#include "option_checks.h"
#include "scene/builtin_scenes.h"
#include "scene/light_generator.h"
#include "scene/settings_schema.h"

namespace lucerna::cli {

namespace {

[[noreturn]] void invalid(const std::string& flag, const std::string& message) {
    throw CLI::ValidationError(flag, message);
}

std::string number(double v) {
    return fmt::format("{}", v);
}

// "an integer in [1, 31]", "an integer >= 0".
std::string describeInteger(const Range& r) {
    if (r.hi >= double(std::numeric_limits<int>::max()))
        return fmt::format("an integer >= {}", number(r.lo));
    return fmt::format("an integer in [{}, {}]", number(r.lo), number(r.hi));
}

float parseFloat(const SettingSpec& spec, const std::string& text, const std::string& what) {
    float v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v) ||
        !spec.range.contains(double(v)))
        invalid(spec.flag, fmt::format("expected {}, got '{}'", what, text));
    return v;
}

template <class T>
T parseValue(const SettingSpec& spec, const std::string& text) {
    if constexpr (IsOptional<T>::value) {
        return parseValue<typename T::value_type>(spec, text);
    } else if constexpr (std::is_same_v<T, int>) {
        int64_t v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || end != text.data() + text.size() ||
            !spec.range.contains(double(v)))
            invalid(spec.flag,
                    fmt::format("expected {}, got '{}'", describeInteger(spec.range), text));
        return int(v);
    } else if constexpr (std::is_same_v<T, float>) {
        return parseFloat(spec, text, spec.range.describe());
    } else if constexpr (std::is_same_v<T, Color3f>) {
        const std::string what = "a colour R,G,B or one grey value, each " + spec.range.describe();
        std::vector<std::string> parts;
        size_t begin = 0;
        for (size_t comma; (comma = text.find(',', begin)) != std::string::npos; begin = comma + 1)
            parts.push_back(text.substr(begin, comma - begin));
        parts.push_back(text.substr(begin));
        if (parts.size() == 1) return Color3f{parseFloat(spec, parts[0], what)};
        if (parts.size() != 3) invalid(spec.flag, fmt::format("expected {}, got '{}'", what, text));
        return {parseFloat(spec, parts[0], what), parseFloat(spec, parts[1], what),
                parseFloat(spec, parts[2], what)};
    } else {
        try {
            return parseEnum<T>(text);
        } catch (const Error& e) {
            invalid(spec.flag, e.what());
        }
    }
}

// `unset`: what an optional setting that is not set means (SettingSpec::unset).
template <class T>
std::string defaultText(const T& v, const char* unset = nullptr) {
    if constexpr (IsOptional<T>::value) {
        return v ? defaultText(*v) : unset ? unset : "the scene's";
    } else if constexpr (std::is_same_v<T, bool>) {
        return v ? "on" : "off";
    } else if constexpr (std::is_same_v<T, float>) {
        return fmt::format("{}", v);  // the shortest text of the float (0.001, not 0.00100000005)
    } else if constexpr (std::is_same_v<T, int>) {
        return number(double(v));
    } else if constexpr (std::is_same_v<T, Color3f>) {
        return fmt::format("{},{},{}", v.x, v.y, v.z);
    } else {
        return toString(v);
    }
}

std::string negationOf(const SettingSpec& spec) {
    return spec.negation ? spec.negation : "--no-" + std::string(spec.flag).substr(2);
}

// What a setting accepts, for --help (plain) and the Markdown table (`code` names).
template <class T>
std::string acceptedText(const SettingSpec& spec, bool markdown) {
    using V = typename std::conditional_t<IsOptional<T>::value, T, std::optional<T>>::value_type;
    if constexpr (std::is_same_v<V, bool>) {
        return markdown ? fmt::format("boolean (`{}`: false)", negationOf(spec)) : "";
    } else if constexpr (std::is_same_v<V, int>) {
        return describeInteger(spec.range);
    } else if constexpr (std::is_same_v<V, float>) {
        return spec.range.describe();
    } else if constexpr (std::is_same_v<V, Color3f>) {
        return (markdown ? "R,G,B (TOML, JSON: [r, g, b]), each " : "R,G,B, each ") +
               spec.range.describe();
    } else {
        if (!markdown) return enumList<V>();
        std::string values;
        for (const EnumName<V>& n : namesOf<V>())
            values += (values.empty() ? "`" : ", `") + std::string(n.name) + "`";
        return values;
    }
}

// The help line: the phrase, then what is accepted and the default.
template <class T>
std::string helpText(const SettingSpec& spec, const T& defaultValue) {
    const std::string accepted = acceptedText<T>(spec, false);
    return fmt::format("{} ({}{}default {})", spec.help, accepted, accepted.empty() ? "" : "; ",
                       defaultText(defaultValue, spec.unset));
}

}  // namespace

void SettingsOptions::add(CLI::App* cmd) {
    const RenderSettings defaults;
    visitSettings(defaults, [&](const SettingSpec& spec, const auto& value) {
        using T = std::decay_t<decltype(value)>;
        Entry e;
        e.key = spec.key;
        if constexpr (std::is_same_v<T, bool>) {
            e.flagSum = std::make_unique<int64_t>(0);
            int64_t* sum = e.flagSum.get();
            e.option = cmd->add_flag_function(
                fmt::format("{},!{}", spec.flag, negationOf(spec)),
                [sum](int64_t count) { *sum = count; },
                fmt::format("{} ({}: off; default {})", spec.help, negationOf(spec),
                            defaultText(value, spec.unset)));
        } else {
            e.text = std::make_unique<std::string>();
            e.option = cmd->add_option(spec.flag, *e.text, helpText(spec, value));
        }
        entries_.push_back(std::move(e));
    });
    auto shorthand = [&](auto& list, const char* flag, const char* help) {
        auto text = std::make_unique<std::string>();
        CLI::Option* option = cmd->add_option(flag, *text, help);
        list.emplace_back(option, std::move(text));
    };
    shorthand(size_, "--size", "WIDTHxHEIGHT: --width and --height in one (default 1280x720)");
    shorthand(shadowBias_, "--shadow-bias",
              "CONSTANT,SLOPE,NORMAL: the three shadow map biases in texels in one (default "
              "0.5,1,1)");
    // The memory budget (core/memory_budget.h), set while the command line is parsed, so it
    // holds before the scene and its textures load.
    cmd->add_option_function<std::string>(
        "--max-memory",
        [](const std::string& text) {
            try {
                memory::setBudget(memory::parseSize(text));
            } catch (const Error& e) {
                invalid("--max-memory", e.what());
            }
        },
        fmt::format("memory the scene and frame may take, e.g. 512M or 4G (0: no limit; "
                    "default half the physical memory, {})",
                    memory::formatBytes(memory::defaultBudget())));
}

void SettingsOptions::applyTo(RenderSettings& settings) const {
    for (const auto& [option, text] : size_) {
        if (option->count() == 0) continue;
        std::tie(settings.width, settings.height) = parseSize(*text, "--size");
    }
    for (const auto& [option, text] : shadowBias_) {
        if (option->count() == 0) continue;
        float b[3]{};
        char c1 = 0, c2 = 0, rest = 0;
        if (std::sscanf(text->c_str(), "%f%c%f%c%f%c", &b[0], &c1, &b[1], &c2, &b[2], &rest) != 5 ||
            c1 != ',' || c2 != ',')
            invalid("--shadow-bias",
                    "expected CONSTANT,SLOPE,NORMAL in texels, got '" + *text + "'");
        for (float v : b)
            if (!(v >= 0 && v <= 1000))
                invalid("--shadow-bias",
                        fmt::format("each bias must be in 0..1000 texels, got '{}'", *text));
        ShadowOptions& so = settings.shadowOptions;
        so.constantBias = b[0], so.slopeBias = b[1], so.normalBias = b[2];
    }
    visitSettings(settings, [&](const SettingSpec& spec, auto& value) {
        using T = std::decay_t<decltype(value)>;
        for (const Entry& e : entries_) {
            if (e.key != spec.key || e.option->count() == 0) continue;
            if constexpr (std::is_same_v<T, bool>) {
                if (*e.flagSum == 0)
                    invalid(spec.flag,
                            fmt::format("given both as {} and {}", spec.flag, negationOf(spec)));
                value = *e.flagSum > 0;
            } else {
                value = parseValue<T>(spec, *e.text);
            }
        }
    });
}

std::string settingsMarkdown() {
    std::string md =
        "| key (`[render]`, saved view) | flag | values | default | meaning |\n"
        "|---|---|---|---|---|\n";
    const RenderSettings defaults;
    visitSettings(defaults, [&](const SettingSpec& spec, const auto& value) {
        using T = std::decay_t<decltype(value)>;
        const std::string values = acceptedText<T>(spec, true);
        md += fmt::format("| `{}` | `{}` | {} | {} | {} |\n", spec.key, spec.flag, values,
                          defaultText(value, spec.unset), spec.help);
    });
    return md;
}

void LightOptions::add(CLI::App* cmd) {
    cmd->add_option("--lights", count,
                    "generate N point lights where the benchmark puts them (0: the scene's "
                    "lights; default 0)");
    cmd->add_option("--light-range", range,
                    "generated lights' range: small (1-2), large (35-40) or MIN,MAX (default "
                    "small)");
    cmd->add_option("--light-seed", seed, "generated lights' seed (default 2012)");
    cmd->add_option("--light-intensity", intensity, "generated lights' intensity (default 1)");
    cmd->add_flag("--keep-scene-lights", keepSceneLights,
                  "generated lights besides the scene's (default: instead of them)");
}

std::pair<float, float> LightOptions::rangeInterval() const {
    if (range == "small") return {1.0f, 2.0f};
    if (range == "large") return {35.0f, 40.0f};
    float lo = 0, hi = 0;
    char comma = 0, extra = 0;
    if (std::sscanf(range.c_str(), "%f%c%f%c", &lo, &comma, &hi, &extra) != 3 || comma != ',' ||
        !(lo > 0) || !(hi >= lo) || !std::isfinite(hi))
        invalid("--light-range",
                "expected small (1-2), large (35-40) or MIN,MAX with 0 < MIN "
                "<= MAX, got '" +
                    range + "'");
    return {lo, hi};
}

void LightOptions::check() const {
    if (count < 0 || count > 1000000) invalid("--lights", "must be in 0..1000000");
    if (!(intensity >= 0) || !std::isfinite(intensity))
        invalid("--light-intensity", "must be a finite number >= 0");
    (void)rangeInterval();
}

void LightOptions::applyTo(Scene& scene, const std::string& source) const {
    if (count <= 0) return;
    LightGeneratorSpec spec;
    spec.count = count;
    spec.seed = seed;
    spec.bounds = generatedLightBounds(source, scene);
    std::tie(spec.rangeMin, spec.rangeMax) = rangeInterval();
    spec.intensity = intensity;
    std::vector<Light> lights = generateLights(spec);
    if (!keepSceneLights) scene.lights.clear();
    scene.lights.insert(scene.lights.end(), lights.begin(), lights.end());
}

}  // namespace lucerna::cli
