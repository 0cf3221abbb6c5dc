// Scenes built in code, selectable as `builtin:NAME`, so a fresh machine renders without assets.
//   demo    a small showcase: a floor, a sphere, a box, a torus, a cone, a few lights
//   atrium  a Sponza-like hall of about 200k triangles (floor, columns, arches, spheres); the
//           many-light benchmark scene
//   triangles-1m  one mesh of 1,000,000 small triangles in 16 view-filling sheets (benchmark)
//   (for tests: "cube", a unit box and one light; "spheres", three spheres over a plane)
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"

namespace lucerna {

std::vector<std::string> builtinSceneNames();
// Throws Error listing the valid names for an unknown one.
Scene makeBuiltinScene(const std::string& name);

// The atrium's interior, where the many-light benchmarks place generated lights (a little
// inside the walls, the floor and the wall tops).
Bounds3f atriumLightBounds();

// Where generated lights go for a scene loaded from `source` (the loadScene() argument): the
// atrium's interior for builtin:atrium, else the scene's bounds (a 10-unit cube about the
// origin for an empty scene).
Bounds3f generatedLightBounds(const std::string& source, const Scene& scene);

}  // namespace lucerna
