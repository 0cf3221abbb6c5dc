// Procedural meshes in object space, centred on the origin unless stated. All but the plane
// are closed: watertight by welded position (every edge, compared by its two end positions,
// is shared by exactly two triangles running opposite ways); UV seams duplicate vertices with
// bit-identical positions. All have unit normals, UVs (origin lower left, v growing with y
// on the sides) and counter-clockwise front faces pointing outward.
#pragma once

#include <cstddef>

#include "scene/mesh.h"

namespace lucerna {

// Square in the xz-plane, side `size`, facing +y, subdivided into divisions² quads.
Mesh makePlane(float size = 1.0f, int divisions = 1);
// Axis-aligned box of the given full extents, flat normals (24 vertices, 12 triangles).
Mesh makeBox(Vec3f extents = {1, 1, 1});
// UV sphere: `segments` around y, `rings` from pole to pole.
Mesh makeSphere(float radius = 0.5f, int segments = 32, int rings = 16);
// Capped cylinder along y, from −height/2 to +height/2.
Mesh makeCylinder(float radius = 0.5f, float height = 1.0f, int segments = 32);
// Capped cone along y, base at −height/2, apex at +height/2.
Mesh makeCone(float radius = 0.5f, float height = 1.0f, int segments = 32);
// Torus about y: ring radius `major`, tube radius `minor`.
Mesh makeTorus(float major = 0.5f, float minor = 0.2f, int segments = 32, int sides = 16);

// What a generator makes, from its arguments alone, so a size is checked against the memory
// budget before generating: vertices (position, normal, uv: 32 bytes each) and triangles
// (3 indices: 12 bytes). Sums saturate rather than wrap.
struct MeshSize {
    size_t vertices = 0, triangles = 0;
    size_t bytes() const;
};
MeshSize planeSize(int divisions);
MeshSize sphereSize(int segments, int rings);
MeshSize cylinderSize(int segments);
MeshSize coneSize(int segments);
MeshSize torusSize(int segments, int sides);

}  // namespace lucerna
