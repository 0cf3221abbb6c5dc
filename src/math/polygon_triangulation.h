// Triangulation of one simple or weakly simple polygon (a face of an OBJ file) by ear clipping
// in its best-fit plane.
//
// The plane is the one of Newell's normal (Newell, in Sutherland et al. 1974; also "Graphics
// Gems III", Filippo Tampieri, "Newell's method for computing the plane equation of a
// polygon"), so slightly non-planar faces work and the triangles keep the face's winding.
// Ears are clipped as in Eberly, "Triangulation by Ear Clipping" (Geometric Tools, 2002):
// a vertex is an ear tip when it is strictly convex and no other vertex lies in the closed
// triangle it forms with its neighbours. Weakly simple polygons are handled too:
// - a bridge (a ring or a keyhole drawn as one loop: the outer and inner loops joined by an
//   edge walked twice) repeats its two end points; a vertex at the same place as a corner of
//   the candidate ear blocks it only if one of its edges leaves that corner into the ear;
// - collinear runs (180° vertices) are never ear tips but stay vertices, so they are kept;
// - zero-length edges and spikes (a vertex whose neighbours coincide) are removed without a
//   triangle when nothing else can be clipped.
// A simple or weakly simple polygon of n vertices gives n − 2 triangles whose areas sum to the
// polygon's. Fewer (or `complete` false) means the face was degenerate or self-intersecting:
// what remained after the last ear was fanned, and the caller should warn.
//
// Convex quads are split along their shorter diagonal (as tinyobjloader does, so existing
// models keep their triangles). Cost: O(n²) per ear, O(n³) per face; faces are bounded by the
// caller (the OBJ reader accepts at most 255 vertices).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "math/vec.h"

namespace lucerna {

struct PolygonTriangulation {
    // Corners as indices into the polygon's vertex list, in the polygon's winding.
    std::vector<std::array<uint32_t, 3>> triangles;
    // False when ear clipping stalled (a self-intersecting or degenerate face) and the rest
    // was fanned.
    bool complete = true;
};

// Newell's normal of the closed polygon `points` (not normalised; its length is twice the
// area of a planar polygon). Computed in double about the centroid.
std::array<double, 3> newellNormal(std::span<const Vec3f> points);

// Triangulates the polygon `points` (3 or more vertices, in order, without repeating the
// first at the end). A polygon whose Newell normal is zero (all points collinear) gives no
// triangles and complete = false.
PolygonTriangulation triangulatePolygon(std::span<const Vec3f> points);

}  // namespace lucerna
