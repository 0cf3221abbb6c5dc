// The vertex stage of a frame (DESIGN §3 step 2, before any lighting): each object's bounds,
// view-frustum culling per object, clip-space vertices for the raster core and, when the frame
// shades or shows world-space data, world-space positions and unit normals; then the draw
// lists, opaque in scene order and transparent sorted far to near.
// Source: the conservative box test of view-frustum culling (a box is culled when its eight
// corners lie outside one plane of the clip volume); the painter's sort per object for blended
// surfaces, as OpenGL applications order transparent objects.
// Cost: one parallel loop over the frame's vertices (a 4×4 transform to clip space; with world
// vertices also 3×4 and 3×3 transforms and a normalisation, FloatH vertices at a time), eight
// corner transforms per object, a sort of the transparent draws. Memory: 16 bytes per vertex
// (clip), 24 more with world vertices (ObjectVertices).
// The Gouraud and flat lighting of the vertices is not here: it needs the shading layers
// (src/pipelines/vertex_lighting.h) and fills ObjectVertices::lit afterwards.
#pragma once

#include <span>
#include <vector>

#include "core/parallel.h"
#include "math/transform.h"
#include "raster/geometry.h"
#include "raster/vertex_transform.h"
#include "scene/scene.h"

namespace lucerna::raster {

// Per-object output of the vertex stage. Arrays are filled only when the frame needs them.
struct ObjectVertices {
    ClipVertices clip;
    std::vector<Vec3f> positions;  // world space
    std::vector<Vec3f> normals;    // world space, unit length
    Bounds3f objectBounds;         // the mesh's bounds (texture mapping functions)
    Bounds3f worldBounds;          // the object's bounds in world space (light culling)
    // Gouraud and flat: the lit colour of every vertex (Gouraud) or triangle (flat), the sums
    // the view shows. For a textured material the vertex stage splits what the maps multiply:
    // `colors` holds ambient + diffuse (× diffuse map per pixel), `specular` the specular sum
    // (× specular map); the emission mE × emission map is added per pixel. lit[1] is the back
    // side of double-sided materials, lit with the normals flipped (OpenGL's two-sided lighting
    // model), and empty otherwise.
    struct LitSide {
        std::vector<Color3f> colors, specular;
    };
    LitSide lit[2];
    std::vector<float> vertexFog;  // Gouraud with fog: the fog factor of every vertex

    const LitSide& litSide(bool frontFacing) const {
        return frontFacing || lit[1].colors.empty() ? lit[0] : lit[1];
    }
};

// What the frame asks of the vertex stage.
struct VertexStageInputs {
    const Scene& scene;
    const Camera& camera;
    Mat4f clipFromWorld;
    bool worldVertices = false;     // fill ObjectVertices::positions and normals
    bool blendTransparent = false;  // transparent materials go to the blended list (colour
                                    // views); false: every draw is opaque
    bool cull = true;  // view-frustum culling per object; false: every object (ray tracing,
                       // whose secondary rays see what the camera does not)
};

struct VertexStageStats {
    // Objects wholly outside the view volume, skipped before the transform, and their triangles.
    size_t objectsCulled = 0, trianglesCulled = 0;
};

// Keeps its arrays from frame to frame. vertices[i] belongs to Scene::objects[i]; an object
// culled this frame keeps its bounds and stale arrays, and has no draw.
class VertexStage {
public:
    std::vector<ObjectVertices> vertices;
    std::vector<DrawCall> draws;             // opaque, in scene order
    std::vector<DrawCall> transparentDraws;  // blended, far to near
    VertexStageStats stats;

    void run(const ThreadPool& pool, const VertexStageInputs& in);
    // The objects the view volume kept this frame, in scene order.
    std::span<const size_t> visibleObjects() const { return visible_; }

private:
    std::vector<size_t> visible_;
};

// True when every corner of `b` lies outside the same plane of the clip volume
// (−w ≤ x, y, z ≤ w): nothing of it can be seen. Conservative: a box beside a corner of the
// frustum, outside no single plane, is kept.
bool outsideViewVolume(const Mat4f& clipFromWorld, const Bounds3f& b);

}  // namespace lucerna::raster
