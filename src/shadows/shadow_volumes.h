// Stenciled shadow volumes with z-fail counting (`--shadows volume`): for one light, the
// exact hard shadow of every mesh at every pixel's visible point, counted in the raster core's
// 8-bit stencil buffer. The learner's page is docs/techniques/shadow-volumes.md.
//
// What it computes. The shadow volume of an occluder is the region of space it hides from the
// light: the occluder's light-facing surface (the front cap), the quads swept from its
// silhouette edges away from the light to infinity (the sides), and the front cap's copy at
// infinity (the back cap). A point is in shadow when it lies inside some volume. Rasterized from
// the camera, every volume face that lies behind the visible point is counted (z-fail, "Carmack's
// reverse"): back faces +1, front faces −1. The sum is the number of volumes that enclose the
// point, so mask = (stencil == 0). Counting the faces *behind* the point (rather than those in
// front, z-pass) makes the result independent of where the camera is — inside a volume or not —
// because the count starts at infinity, which is outside every volume, instead of at the eye.
//
// Sources: F. Crow, "Shadow Algorithms for Computer Graphics", SIGGRAPH 1977 (shadow volumes);
// T. Heidmann, "Real Shadows, Real Time", IRIS Universe 18, 1991 (the stencil count);
// J. Carmack (2000) and W. Bilodeau, M. Songy (1999) (z-fail); C. Everitt, M. Kilgard,
// "Practical and Robust Stenciled Shadow Volumes for Hardware-Accelerated Rendering", NVIDIA
// 2002, §5–§6 (infinite far plane, caps, vertices at w = 0); the lecture
// (../shared/000_e8a1beb47fc5c1f1.txt, "Stíny": stínová tělesa).
//
// How, per light:
//   1. Per mesh, once (cached by mesh index, rebuilt when its vertex or index count changes):
//      positions welded by exact bits, edge adjacency, and whether the mesh is closed (every
//      edge shared by exactly two triangles running opposite ways). Triangles with two equal
//      welded corners have no area and are left out.
//   2. A depth pass of the opaque objects with the camera's projection made infinite-far
//      (z_clip = w_clip − 2n): points at infinity then land exactly on the far plane
//      (z = w, window depth 1) instead of beyond it, so the back caps are not clipped away.
//      The x, y and w rows are the camera's, so every pixel sees the same surface as the
//      camera pass; the depth values differ, which is why the pass is redone here instead of
//      reusing ScreenInputs::target: the front caps are the very triangles of the visible lit
//      surfaces, and they must fail the depth test Less at exactly those pixels. Drawn from
//      the same clip-space vertices, in the same vertex order, they have bit-identical depths
//      (the invariance Everitt and Kilgard ask of the hardware).
//   3. Per triangle, its side of the light: n·(L − a·L_w) in object space, > 0 facing.
//      Closed meshes: caps = facing triangles, sides = edges between a facing and a
//      non-facing triangle. Open meshes: every triangle is its own volume, turned to face
//      the light if it does not (a quad casts whatever side the light sees); edges shared by
//      two triangles of the same state cancel. A light inside a closed mesh (generalised
//      winding number > ½) takes the non-facing triangles, turned, as caps.
//   4. Vertices at infinity: X∞ = (p·L_w − L, 0) in homogeneous coordinates (directional:
//      the light's direction for every vertex, so the sides meet in one point and the back
//      cap vanishes). Orthographic cameras cannot put infinity on a finite far plane (their
//      depth is affine in distance); there the volumes are extruded to a finite distance
//      beyond the scene's bounds and the far plane is moved to enclose them.
//   5. Stencil pass: no colour, no depth write, depth test Less, both faces, back faces
//      IncrementWrap on depth fail, front faces DecrementWrap on depth fail. Caps that were
//      turned are drawn in their original vertex order (bit-identical depths again) in a
//      second pass with the two operations swapped.
//
// Stencil width: 8 bits, wrapping. z-fail sums +1 and −1 terms; wrapping arithmetic is
// arithmetic modulo 256, and sums modulo 256 do not depend on the order of the terms, so the
// stencil holds the true count mod 256 whatever order the tiles' triangles arrive in, even when
// intermediate values go "negative". It is wrong only when 256·k volumes overlap at one point
// (count ≡ 0): a lit result inside 256 nested volumes.
//
// Parameters: none. Units: world. Robustness: triangles whose plane contains the light (value 0)
// and triangles with a vertex at the light are treated as non-facing (closed) or skipped (open);
// any consistent choice keeps a closed volume closed. Cost: one depth pass plus the volumes'
// fill per light — the sides of large occluders cover much of the screen (fill-rate bound, the
// method's known cost); measured figures are in the doc page.
// Known artifacts: none in the mask beyond pixels on exact shadow edges; the volumes' shadows
// are the faceted shadows of the mesh (no smoothing), and the wrap limit above. Inconsistently
// wound open meshes can leave a one-pixel line where two triangles meet with the same winding.
#pragma once

#include <cstdint>
#include <vector>

#include "raster/framebuffer.h"
#include "raster/vertex_transform.h"
#include "shadows/screen_shadows.h"

namespace lucerna::shadows {

// Per-mesh adjacency, built once.
struct MeshAdjacency {
    uint64_t fingerprint = 0;  // Mesh::fingerprint() of the mesh it was built from (cache key)
    // Triangle edge e = 3·t + k runs from corner k to corner k + 1 (mod 3): opposite[e] is the
    // edge of the neighbour that runs the other way, or -1 (a border, a non-manifold edge).
    std::vector<int32_t> opposite;
    std::vector<uint8_t> collapsed;  // per triangle: two corners welded together (no area)
    bool closed = false;
    size_t memoryBytes() const;
};

// Builds the adjacency of `mesh` with positions welded by exact bits.
MeshAdjacency buildAdjacency(const Mesh& mesh);

// What the last computeMask drew.
struct ShadowVolumeStats {
    int closedMeshes = 0;        // casters that used silhouettes and caps
    int openMeshes = 0;          // casters that extruded every triangle (not closed)
    int lightInside = 0;         // closed casters with the light inside (turned caps)
    size_t capTriangles = 0;     // front caps
    size_t silhouetteEdges = 0;  // side quads
    size_t volumeTriangles = 0;  // everything drawn into the stencil
    double depthMs = 0, volumeMs = 0, totalMs = 0;
};

class ShadowVolumes final : public ScreenTechnique {
public:
    void computeMask(const ScreenInputs& frame, int source, std::span<float> out) override;
    const char* name() const override { return "volume"; }

    const ShadowVolumeStats& stats() const { return stats_; }
    size_t memoryBytes() const;

private:
    // The light and camera as computeMask's steps see them.
    struct VolumeLight {
        Vec4f world;       // homogeneous: (position, 1) or (direction towards the light, 0)
        Vec3f position;    // world.xyz
        bool perspective;  // the camera's projection
        Vec3f centre;      // the scene's bounding sphere (orthographic extrusion)
        float radius;
    };

    const MeshAdjacency& adjacency(const Scene& scene, int mesh);
    // The steps of computeMask (the numbers of the list above).
    void buildObjectVolume(const Scene& scene, size_t object, const VolumeLight& light);
    float classifyTriangles(const Object& obj, const Mesh& mesh, const MeshAdjacency& adj,
                            const Vec4f& lightObject, bool lightInside, const VolumeLight& light);
    void extrude(const Mesh& mesh, const Mat4f& objectFromWorld, const Vec4f& lightObject,
                 float homothety, const VolumeLight& light, std::vector<Vec4f>& ext) const;
    void appendVolume(const Mesh& mesh, const MeshAdjacency& adj, bool onePoint,
                      std::vector<uint32_t>& vol, std::vector<uint32_t>& turned);
    void fitOrthographicFar(const Scene& scene, const Mat4f& camera, Mat4f& volumeFromWorld) const;
    void transformVolumes(const ScreenInputs& frame, const Mat4f& volumeFromWorld,
                          bool perspective);
    void drawOccluderDepth(const ScreenInputs& frame);
    void countVolumes(const ScreenInputs& frame);

    std::vector<MeshAdjacency> adjacency_;  // by mesh index
    std::vector<uint8_t> adjacencyValid_;
    raster::Framebuffer fb_;                     // depth of the infinite-far pass, stencil
    std::vector<raster::ClipVertices> clip_;     // per object: its vertices, then X∞
    std::vector<std::vector<uint32_t>> volume_;  // per object: caps, back caps, sides
    std::vector<std::vector<uint32_t>> turned_;  // per object: turned caps (original order)
    std::vector<std::vector<Vec4f>> extruded_;   // per object: X∞, homogeneous, object space
    std::vector<int8_t> state_;                  // per triangle scratch
    ShadowVolumeStats stats_;
};

}  // namespace lucerna::shadows
