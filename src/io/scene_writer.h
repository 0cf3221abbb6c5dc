// Writing a scene as a Lucerna TOML scene file (docs/scene-format.md, "Exporting"), the inverse
// of toml_scene.cpp: whatever loadScene() read (builtin:NAME, glTF, OBJ, TOML) can be saved,
// edited by hand and loaded again to render the same image, bit for bit.
//
// Layout: `DIR/NAME.toml` and, beside it, the folder `DIR/NAME-assets/` with
//   - one OBJ file per mesh that an object uses (`mesh3-sphere.obj`: positions, texture
//     coordinates and normals, one `f v/vt/vn` line per triangle, no MTL), shared by every
//     object that instances the mesh;
//   - one image per texture a material uses: 8-bit texels as a PNG of the same bytes, float
//     texels (the built-in scenes' procedural textures) as a PFM of the same 32-bit floats.
// Objects are written with `mesh =` and a row-major `matrix`, materials (those an object uses)
// and lights with every field their kind has, floats as the shortest decimal that reads back
// as the same float.
//
// A material whose maps share wrap, uv scale and uv offset gets them as material keys; else
// each map is written as a table with its own (`diffuse_map = { file = ..., uv_scale = ... }`).
// What the format cannot express is an error naming the element, never dropped silently: a
// float texture with alpha below 1 (PFM has no alpha). Mesh tangents are not written (OBJ has
// none and the renderer does not read them): a warning says so.
//
// Every file is written atomically (writeFileAtomic), the TOML last: a failed export leaves
// any earlier TOML at the path as it was. Files of an earlier export in the assets folder that
// this one does not write are left there.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scene/render_settings.h"
#include "scene/scene.h"

namespace lucerna {

struct SceneExport {
    std::vector<std::string> files;     // every file written, the TOML last
    std::vector<std::string> warnings;  // what was left out on purpose (mesh tangents)
};

// Writes `scene` with the [render] settings that differ from RenderSettings' defaults to
// `tomlPath` (which must end in .toml) and its assets beside it. `source` is named in the
// file's first comment. Throws Error naming the element or the file.
SceneExport exportTomlScene(const std::string& tomlPath, const Scene& scene,
                            const RenderSettings& settings, const std::string& source);

// The settings that differ from RenderSettings' defaults, as one flat object of dotted keys
// ("shadow_options.pcf") in the schema's order, with a saved view's values (settings_json.h):
// what a scene file's [render] table holds.
nlohmann::ordered_json changedSettings(const RenderSettings& settings);

// A mesh as OBJ text (v, vt, vn, f lines; 1-based indices), as exportTomlScene writes it.
std::string meshToObj(const Mesh& mesh);

// The shortest decimal text that reads back (as a double, then rounded to float, as toml++,
// nlohmann and tinyobjloader read numbers) as exactly `f`; for a TOML file the text always
// parses as a float or an integer. Throws Error for NaN or infinity.
std::string floatText(float f);

}  // namespace lucerna
