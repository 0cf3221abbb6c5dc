// The subcommands that work on a scene without rendering it:
//   lucerna export SCENE -o FILE.toml   the scene as a TOML scene file (io/scene_writer.h)
//   lucerna info SCENE [--json]         what the scene holds: bounds, counts, materials,
//                                       textures, lights, cameras, fog, [render] defaults
// Both throw lucerna::Error for a scene that cannot be loaded or written (exit 1).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "io/scene_loader.h"

namespace lucerna::cli {

// Loads `source`, writes it to `output` and prints what was written to stderr. Returns 0.
int runExport(const std::string& source, const std::string& output);

// `info SCENE`: the scene's summary as text (json = false) or one JSON object on stdout.
int runSceneInfo(const std::string& source, bool json);

// The summary that `info SCENE --json` prints, for a loaded scene.
nlohmann::ordered_json sceneInfoJson(const LoadedScene& loaded, const std::string& source);

}  // namespace lucerna::cli
