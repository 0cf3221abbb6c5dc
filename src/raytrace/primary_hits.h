// Primary rays: one ray through each pixel centre (DESIGN §4: pixel centres at (x+0.5, y+0.5),
// row 0 at the top) and its first hit, as an SoA set of surface points — a G-buffer made by ray
// casting. The shadow benchmarks and tests take their receivers from it, and so will the
// Whitted tracer's first bounce.
//
// A ray's t is the view-space depth (the direction has a forward component of 1), so the segment
// [zNear, zFar] is exactly the rasterizer's depth range. Perspective and orthographic cameras.
#pragma once

#include <cstdint>
#include <vector>

#include "core/aligned.h"
#include "core/parallel.h"
#include "raytrace/embree_scene.h"
#include "raytrace/shadow_rays.h"
#include "scene/camera.h"

namespace lucerna::raytrace {

// The ray through normalised device coordinates (ndcX, ndcY) ∈ [−1, 1]² (y up) of a view of
// the given aspect (width / height), from tnear = zNear to tfar = zFar in view depth.
Ray cameraRay(const Camera& camera, float aspect, float ndcX, float ndcY);

struct PrimaryHits {
    int width = 0, height = 0;
    // Per pixel, row-major: world position rebuilt from the hit's barycentrics and the unit
    // geometric normal (front side of the triangle); misses hold 0 in both (non-surface points
    // for the shadow functions).
    AlignedVector<float> px, py, pz, nx, ny, nz;
    std::vector<Hit> hits;  // per pixel; Hit::valid() false for a miss
    int64_t hitCount = 0;

    ShadowPoints points() const {
        return {{px.data(), py.data(), pz.data()},
                {nx.data(), ny.data(), nz.data()},
                int64_t(px.size())};
    }
};

// Traces width × height primary rays of `camera` in parallel (rows of pixels per task).
// Throws lucerna::Error for a camera that fails Camera::validate or a non-positive size.
PrimaryHits tracePrimaryHits(const EmbreeScene& scene, const Camera& camera, int width, int height,
                             const ThreadPool& pool);

}  // namespace lucerna::raytrace
