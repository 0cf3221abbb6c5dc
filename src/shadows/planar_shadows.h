// Planar projected shadows (`--shadows planar`): the lecture's "projection methods".
// For one light, every object is flattened onto each planar receiver by the projection from the
// light, and the flattened geometry marks the receiver's pixels as shadowed, once each, through
// the stencil. The learner's page is docs/techniques/planar-shadows.md.
//
// The projection matrix. Light L in homogeneous coordinates (point: (Lx, Ly, Lz, 1);
// directional: (towards the light, 0), a point at infinity) and plane π = (a, b, c, d) with
// π·X = a·x + b·y + c·z + d·w = 0 on the plane. The point where the line through L and X meets
// the plane is a combination X' = α·X + β·L with π·X' = 0: α·(π·X) + β·(π·L) = 0, so with
// α = π·L, β = −π·X:
//     X' = (π·L)·X − (π·X)·L,   i.e.   M = (π·L)·I − L·πᵀ   (4×4, homogeneous).
// Check: π·X' = (π·L)(π·X) − (π·X)(π·L) = 0, and X' lies on the line of X and L. For a light at
// infinity it is the parallel projection along the light's direction; the same matrix serves
// both (Blinn, "Me and My (Fake) Shadow", IEEE CG&A 1988).
//
// Which parts may cast. With π oriented so that π·L > 0 (the light's side is positive), only
// points with 0 ≤ π·X (above the plane) and, for a local light, π·X ≤ π·L (closer to the plane
// than the light's own height, i.e. not "behind" the light) lie between the light and the
// plane. Points below the plane would project onto it although they cannot shadow its lit side;
// points above the light's height get w' = π·L − π·X < 0 and project through the light onto
// the plane's far side (an "anti-shadow"). Each caster triangle is clipped against those two
// planes in world space (Sutherland–Hodgman) before it is projected.
//
// Per light, per receiver:
//   1. Stencil ← 0; draw the receiver with depth test LessEqual against the camera depth in
//      ScreenInputs::target (the same clip-space vertices as the camera pass: equal depths),
//      no depth write, stencil Replace 1: its visible pixels hold 1.
//   2. Draw every other object's clipped, projected triangles with depth test Always (they lie
//      in the receiver's plane: testing depth would z-fight), stencil test Equal 1 and
//      IncrementClamp on pass: the first fragment at a pixel turns 1 into 2 and every later one
//      fails the test, so overlapping casters darken a pixel once (no double darkening).
//   3. Pixels at 2 get mask 0; pixels at 1 whose camera-facing side faces away from the light
//      get 0 too (the receiver's own shadow); the others keep 1.
//
// Receivers: planar objects, detected per mesh and cached (rebuilt when its vertex or index
// count changes): the plane of the largest triangle, and every vertex within 1e-5 of the
// mesh's bounding-box diagonal of it. Non-planar objects receive no planar shadow: the method's
// known limit (docs/techniques/planar-shadows.md compares with ray tracing). Parameters: none.
// Cost: receivers × casters triangles, clipped on the CPU, plus one stencil clear per receiver:
// the method suits a floor and a few walls, not a whole scene.
#pragma once

#include <cstdint>
#include <vector>

#include "raster/vertex_transform.h"
#include "shadows/screen_shadows.h"

namespace lucerna::shadows {

// M = (π·L)·I − L·πᵀ: projects homogeneous points from L onto the plane π.
Mat4f planarProjection(Vec4f plane, Vec4f light);

// Whether a mesh is planar and its plane in object space (unit normal n, n·x + d = 0).
struct MeshPlane {
    uint64_t fingerprint = 0;  // Mesh::fingerprint() (cache key)
    bool planar = false;
    Vec3f normal{0, 0, 1};
    float d = 0;
};
MeshPlane detectPlane(const Mesh& mesh);

struct PlanarShadowStats {
    int receivers = 0;  // planar objects used as receivers
    int nonPlanar = 0;  // objects that receive no planar shadow
    size_t projectedTriangles = 0;
    double totalMs = 0;
};

class PlanarShadows final : public ScreenTechnique {
public:
    void computeMask(const ScreenInputs& frame, int source, std::span<float> out) override;
    const char* name() const override { return "planar"; }
    const PlanarShadowStats& stats() const { return stats_; }

private:
    std::vector<MeshPlane> planes_;  // by mesh index
    std::vector<uint8_t> planeValid_;
    std::vector<std::vector<Vec3f>> world_;  // per object: world positions
    raster::ClipVertices receiver_, projected_;
    std::vector<uint32_t> projectedIndices_;
    PlanarShadowStats stats_;
};

}  // namespace lucerna::shadows
