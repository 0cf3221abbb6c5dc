// Mesh-building helpers shared by the procedural primitives and the built-in scenes: vertex
// appending, a rectangular grid, merging a transformed mesh into another, and the arcade (a
// row of round arches in a wall) that the atrium is built from. Private to src/scene and its
// tests; scene files and loaders use primitives.h.
#pragma once

#include <cstdint>
#include <string_view>

#include "math/transform.h"
#include "scene/material.h"
#include "scene/mesh.h"

namespace lucerna {

// Appends one vertex (position, unit normal, uv) and returns its index.
uint32_t addVertex(Mesh& mesh, Vec3f position, Vec3f normal, Vec2f uv);
// Appends the triangle (a, b, c), counter-clockwise seen from the front.
void addTriangle(Mesh& mesh, uint32_t a, uint32_t b, uint32_t c);
// Appends the quad a-b-c-d (counter-clockwise seen from the front) as (a, b, c), (a, c, d).
void addQuad(Mesh& mesh, uint32_t a, uint32_t b, uint32_t c, uint32_t d);

// Throws Error "<what>: <parameter> must be ..." unless lo <= value <= hi.
void requireCount(std::string_view what, std::string_view parameter, int value, int lo, int hi);
// Throws Error unless value is finite and > 0.
void requirePositive(std::string_view what, std::string_view parameter, float value);

// Largest segment, ring or division count a primitive accepts: 4096² quads (33.5 M triangles,
// ~1 GB of vertex data) is already far past any useful mesh, and indices stay in 32 bits.
constexpr int kMaxSubdivisions = 4096;

// Rectangle in the xz-plane centred on the origin, facing +y: `width` along x, `depth` along
// z, nx × nz quads, (nx + 1)(nz + 1) vertices, 2·nx·nz triangles. uv = (0, 0) at (−x, +z) and
// (1, 1) at (+x, −z), so that seen from above with −z away from the viewer v grows away.
// Open: its rim edges belong to one triangle each.
Mesh makeGrid(float width, float depth, int nx, int nz);

// Appends `src` transformed by worldFromObject (normals by its normal matrix, renormalised) to
// `dst`. A transform with a negative determinant would flip the winding, so it is rejected.
// Equal input positions give bit-identical output positions, so closed meshes stay closed.
void appendMesh(Mesh& dst, const Mesh& src, const Mat4f& worldFromObject);

// An arcade: `bays` round arches side by side in a wall, as one closed mesh. Local frame: x
// along the row (bays centred on x = 0, `span` apart), y up from the springing line (y = 0,
// where the arches start) to the wall top at y = span / 2, z across the wall (thickness
// `thickness`, centred). Each bay is the square [−span/2, span/2] × [0, span/2] minus a half
// disk of radius `radius` (< span/2), sampled with `segments` steps (a multiple of 4 so that
// the square's upper corners are exact vertices). Faces: front (+z), back (−z), intrados
// (the arch's underside, facing its centre), top, feet (−y) and the two end faces (±x).
// Triangles: bays·(7·segments + 4) + segments.
Mesh makeArcade(int bays, float span, float radius, float thickness, int segments);

// A Phong material with ambient = diffuse (the usual MTL/OpenGL choice, so the scene's ambient
// light tints the surface's own colour).
Material makePhongMaterial(std::string name, Color3f diffuse, Color3f specular, float shininess,
                           Color3f emission = Color3f{0.0f}, bool doubleSided = false);

}  // namespace lucerna
