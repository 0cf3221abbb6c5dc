// The render settings as command-line options, generated from the settings schema
// (scene/settings_schema.h): one option per setting, its help text with the range or the
// enum's names and the default; booleans as a flag and its negation (--vertex-fog,
// --no-vertex-fog). Two shorthands: --size WIDTHxHEIGHT and --shadow-bias CONSTANT,SLOPE,NORMAL.
// Also the generated lights (--lights N and its companions), which replace or join the scene's
// lights before the frame.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "scene/render_settings.h"
#include "scene/scene.h"

namespace lucerna::cli {

class SettingsOptions {
public:
    // Adds the options to `cmd` (call once per subcommand that renders).
    void add(CLI::App* cmd);
    // Puts the options given on the command line over `settings`. Throws CLI::ValidationError
    // naming the option for a value that does not parse or lies outside the setting's range.
    void applyTo(RenderSettings& settings) const;

private:
    struct Entry {
        std::string key;
        CLI::Option* option = nullptr;
        std::unique_ptr<std::string> text;  // the value of an option
        std::unique_ptr<int64_t> flagSum;   // a boolean: +1 per flag, -1 per negation
    };
    std::vector<Entry> entries_;
    std::vector<std::pair<CLI::Option*, std::unique_ptr<std::string>>> size_, shadowBias_;
};

// Every setting as a Markdown table (key, flag, values, default, meaning): `lucerna info
// --settings`, the source of docs/settings.md.
std::string settingsMarkdown();

// `--lights N` and its companions: N seeded point lights (scene/light_generator.h) where the
// benchmark puts them (builtin_scenes.h, generatedLightBounds).
struct LightOptions {
    int count = 0;  // 0: the scene's lights only
    std::string range = "small";
    uint64_t seed = 2012;
    float intensity = 1.0f;
    bool keepSceneLights = false;

    void add(CLI::App* cmd);
    // Throws CLI::ValidationError naming the option.
    void check() const;
    // The range interval --light-range names: small (1, 2), large (35, 40) or MIN,MAX.
    std::pair<float, float> rangeInterval() const;
    // With count > 0: the lights generated into `scene` (after or instead of its own).
    void applyTo(Scene& scene, const std::string& source) const;
};

}  // namespace lucerna::cli
