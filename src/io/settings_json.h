// Saved views: a screenshot's settings as JSON, so that `lucerna render --settings FILE`
// reproduces the image the interactive viewer showed, bit for bit.
//
// Format (docs: this header; one object, keys in this order, 2-space indent):
//   { "lucerna_view": 2, "scene": "builtin:demo",   (arrays of numbers on one line)
//     "settings": {...every RenderSettings field...},
//     "camera": {...}, "lights": [{...}, ...], "fog": {...}, "ambient": [r, g, b] }
// "settings" holds every setting of the schema (scene/settings_schema.h) under its key, a
// group's in a nested object ("shadow_options": {"pcf": 1, ...}), an unset fog override as
// null. Enum values use the CLI's names. Contracts:
// - Floats round-trip bit-exactly: each is written as the shortest decimal that reads back
//   (through double, as nlohmann parses) as the same float, e.g. 0.1f as 0.1; where that
//   double rounding could miss, as the exact double of the float (17 digits).
// - An infinite attenuation range is written as null; NaN or infinity anywhere else is refused
//   on write and on read.
// - Missing "camera", "lights", "fog", "ambient" keep the scene's; a missing key inside
//   "settings" (or a light, the camera, the fog) keeps the model's default, so a hand-written
//   file can be short. Unknown keys are errors that list the valid ones (typo protection).
// - Errors read "PATH: FIELD: expected ..., got ..." (FIELD a dotted path with 0-based
//   indices, e.g. settings.shadow_options.pcf, lights[2].cone); syntax errors give
//   PATH:LINE:COLUMN.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "scene/camera.h"
#include "scene/fog.h"
#include "scene/light.h"
#include "scene/render_settings.h"
#include "scene/scene.h"

namespace lucerna {

// A view of a scene as the viewer showed it (a screenshot's JSON): which scene, every render
// setting, the camera, and the scene state the viewer can change (lights: generated, animated,
// edited; fog; ambient). `lucerna render --settings FILE` loads `scene` and applies the rest.
struct SavedView {
    std::string scene = "builtin:demo";  // the loadScene() argument
    RenderSettings settings;
    std::optional<Camera> camera;              // set: the camera the image was seen from
    std::optional<std::vector<Light>> lights;  // set: replace the scene's lights
    std::optional<Fog> fog;                    // set: replace the scene's fog
    std::optional<Color3f> ambient;            // set: replace the scene's ambient sA
};

// Pretty JSON text (2-space indent, number arrays on one line, no trailing newline). Throws
// Error naming the field for a NaN or infinite value (other than an attenuation range of
// +infinity).
std::string savedViewToJson(const SavedView& view);
// Every render setting as one compact JSON object, as a saved view's "settings" holds them (the
// statistics echo). Throws Error naming a NaN or infinite field.
std::string settingsToJson(const RenderSettings& settings);
// Throws Error "PATH: FIELD: expected ..., got ..." for syntax errors (PATH:LINE:COLUMN),
// unknown keys (named, with the valid ones), wrong types, bad enum names (listing the valid
// ones) and out-of-range values; then settings.validate() and camera.validate() run and their
// message is reported with the path.
SavedView parseSavedViewJson(const std::string& text, const std::string& path);
// Reads the file (Error if unreadable); a relative scene file resolves against the view
// file's folder, as saveSavedView writes it.
SavedView loadSavedView(const std::string& path);
// Writes atomically (temp file in the same folder, then rename), so a failed write never
// leaves half a file over a good one; a scene file is written relative to the view's folder.
// Throws Error on failure.
void saveSavedView(const std::string& path, const SavedView& view);
// Puts the view into a loaded scene and settings: settings = view.settings; if camera is set
// it is appended to scene.cameras and settings.camera points at it; lights/fog/ambient
// replace the scene's when set. Calls scene.validate() and settings.validate().
void applySavedView(const SavedView& view, Scene& scene, RenderSettings& settings);

}  // namespace lucerna
