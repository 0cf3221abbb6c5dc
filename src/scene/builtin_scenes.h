// Scenes built in code, selectable as `builtin:NAME`, so a fresh machine renders without assets.
//   demo    the lecture at a glance: a floor, a sphere, a box, a torus, a cone, a cylinder and a
//           chrome mirror sphere under a raking sun, a spot, an area and a point light; shadow
//           maps and fog on
//   atrium  a Sponza-like hall of about 200k triangles (floor, columns, arches, spheres); the
//           many-light benchmark scene
//   triangles-1m  one mesh of 1,000,000 small triangles in 16 view-filling sheets (benchmark)
//   lowpoly coarse spheres and a coarse floor under a spot light: flat, Gouraud and Phong
//           shading differ plainly
//   cornell the Cornell box with its published dimensions and camera, lit by a rectangular area
//           light under the ceiling opening; ray-traced shadows, 512×512
//   glass   a mirror sphere, a glass sphere under an area light (a caustic for a path tracer)
//           and a glass slab on a checker floor: reflection and refraction; ray-traced shadows
//   (for tests: "cube", a unit box and one light; "spheres", three spheres over a plane)
#pragma once

#include <string>
#include <vector>

#include "scene/render_settings.h"
#include "scene/scene.h"

namespace lucerna {

std::vector<std::string> builtinSceneNames();
// Throws Error listing the valid names for an unknown one.
Scene makeBuiltinScene(const std::string& name);
// The render settings a built-in scene starts from, as a scene file's [render] table would set
// them (the demo: shadow maps on; cornell and glass: ray-traced shadows, and cornell 512×512;
// the others: the defaults). Throws like makeBuiltinScene.
RenderSettings builtinSceneSettings(const std::string& name);

// The atrium's interior, where the many-light benchmarks place generated lights (a little
// inside the walls, the floor and the wall tops).
Bounds3f atriumLightBounds();

// Where generated lights go for a scene loaded from `source` (the loadScene() argument): the
// atrium's interior for builtin:atrium, else the scene's bounds (a 10-unit cube about the
// origin for an empty scene).
Bounds3f generatedLightBounds(const std::string& source, const Scene& scene);

}  // namespace lucerna
