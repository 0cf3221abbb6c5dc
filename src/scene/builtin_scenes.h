// Scenes built in code, selectable as `builtin:NAME`, so a fresh machine renders without assets.
//   demo    a small showcase: a floor, a sphere, a box, a torus, a cone, a few lights
//   atrium  a Sponza-like hall of about 200k triangles (floor, columns, arches, spheres); the
//           many-light benchmark scene
//   (more for tests: "cornell", "spheres", "triangles-1m")
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"

namespace lucerna {

std::vector<std::string> builtinSceneNames();
// Throws Error listing the valid names for an unknown one.
Scene makeBuiltinScene(const std::string& name);

}  // namespace lucerna
