// The Embree scene: every object's triangles in world space in one Embree 3 BVH, behind a thin
// RAII wrapper (DESIGN §5: "Embree 3 behind a thin wrapper"). It answers two questions, for one
// ray or for a packet of 16 (one ray per lane of simd::FloatL):
//   occluded  — does anything lie on the segment [tnear, tfar] of the ray? (shadow rays)
//   intersect — the closest hit: t, object, triangle, barycentrics (primary and Whitted rays)
// and hands back the world-space triangles it was built from, so a hit point can be rebuilt
// from its barycentrics on the triangle (more accurate than o + t·d far from the origin).
//
// Build: one Embree triangle geometry per object with a non-empty mesh, geometry id = object
// index, primitive id = triangle index within the object's mesh; vertices transformed by
// worldFromObject once, here. RTC_SCENE_FLAG_ROBUST (watertight triangle test, conservative box
// tests: no ray slips through a shared edge) and RTC_BUILD_QUALITY_HIGH (SAH with spatial
// splits: the ground truth is traced far more often than it is built). The build runs in a
// oneTBB task_arena of the ThreadPool's size, so `--threads N` bounds Embree's threads too.
//
// Threads and determinism: every query is const and thread-safe. occluded() answers do not
// depend on the BVH's shape (each triangle's test is a function of the ray and the triangle
// alone), so they are the same for every thread count; intersect() may pick a different one
// of two triangles hit at exactly the same t (a ray through a shared edge), never a different t.
//
// Errors: Embree reports through rtcSetDeviceErrorFunction; the wrapper records the first
// message and turns it into lucerna::Error after the call that raised it ("Embree: ...").
// Mesh indices out of range are caught before Embree sees them.
//
// Memory: the wrapper keeps world positions (12 bytes per vertex) and indices (12 bytes per
// triangle); Embree's BVH adds about 64 bytes per triangle (memoryBytes()). The atrium's 205,704
// triangles: 4 MB of copies + 13.1 MB of BVH; built in about 0.16 s on one thread.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "core/parallel.h"
#include "math/bounds.h"
#include "scene/scene.h"
#include "shading/illumination.h"  // shading::Vec3T, the lane-generic vector
#include "simd/simd.h"

namespace lucerna::raytrace {

using shading::Vec3T;

// A ray segment: points origin + t·direction for t in [tnear, tfar]. The direction need not be
// unit length; t is measured in units of its length.
template <class F>
struct RayT {
    Vec3T<F> origin, direction;
    F tnear{0.0f};
    F tfar{std::numeric_limits<float>::infinity()};
};
using Ray = RayT<float>;
using RayL = RayT<simd::FloatL>;  // 16 rays, one per lane

// The closest hit of a ray. p = (1 − u − v)·v0 + u·v1 + v·v2 on triangle (v0, v1, v2).
struct Hit {
    float t = std::numeric_limits<float>::infinity();
    int object = -1;    // index into Scene::objects; −1: the ray hit nothing
    int triangle = -1;  // triangle index in that object's mesh
    float u = 0.0f, v = 0.0f;
    bool valid() const { return object >= 0; }
};

// The closest hits of 16 rays, one per lane: object −1 where the ray hit nothing (or the lane
// was inactive); t is +∞ there.
struct HitL {
    simd::FloatL t{std::numeric_limits<float>::infinity()};
    simd::FloatL u{0.0f}, v{0.0f};
    simd::IntL object{-1}, triangle{-1};
    Hit lane(int i) const {
        return object[i] < 0 ? Hit{} : Hit{t[i], object[i], triangle[i], u[i], v[i]};
    }
};

struct EmbreeSceneOptions {
    // Embree's device configuration string ("verbose=1", "isa=avx2", ...); empty: defaults.
    // A string Embree rejects throws lucerna::Error.
    std::string deviceConfig;
    // Upper bound on the bytes Embree may allocate (0: none). Past it the build fails and the
    // constructor throws lucerna::Error (RTC_ERROR_OUT_OF_MEMORY).
    int64_t memoryLimitBytes = 0;
    // Whether objects whose material lets light through (opacity < 1) block shadow rays.
    // false (Whitted's and distributed ray tracing's convention): occluded() passes through
    // them, so glass casts no shadow there; intersect() always sees every object.
    bool transparentOccludes = true;
};

class EmbreeScene {
public:
    // Builds the BVH over every object of `scene` (lights, materials and cameras are not read).
    // An object whose mesh has no triangles adds nothing; a scene without any triangle builds an
    // empty BVH that every ray misses. Throws lucerna::Error for a mesh index or vertex index
    // out of range and for any error Embree reports.
    EmbreeScene(const Scene& scene, const ThreadPool& pool, const EmbreeSceneOptions& options = {});
    ~EmbreeScene();
    EmbreeScene(EmbreeScene&&) noexcept;
    EmbreeScene& operator=(EmbreeScene&&) noexcept;
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    // True where something blocks the segment. Rays with tfar < tnear are not blocked.
    bool occluded(const Ray& ray) const;
    // 16 rays at once (rtcOccluded16); lanes outside `active` come back false. `coherent`
    // tells Embree the rays start close together and point alike (neighbouring pixels towards
    // one light), which lets it use packet traversal; the answers are the same either way.
    simd::MaskL occluded(const RayL& rays, const simd::MaskL& active, bool coherent = true) const;
    // The closest hit with t in [tnear, tfar]; Hit::valid() is false for a miss.
    Hit intersect(const Ray& ray) const;
    // 16 rays at once (rtcIntersect16); lanes outside `active` come back as misses. `coherent`
    // as for occluded(); the hits are those of intersect() ray by ray.
    HitL intersect(const RayL& rays, const simd::MaskL& active, bool coherent = true) const;

    // World-space vertices of a triangle (counter-clockwise seen from the front, as in the mesh;
    // an object whose transform mirrors keeps the mesh's order, and geometricNormal accounts
    // for it).
    std::array<Vec3f, 3> triangle(int object, int triangle) const;
    // The hit point rebuilt from the hit's barycentrics on its world-space triangle.
    Vec3f hitPoint(const Hit& hit) const;
    // Unit normal of the hit's triangle on its front side (the mesh's counter-clockwise side;
    // mirroring transforms accounted for); zero for a degenerate triangle.
    Vec3f geometricNormal(const Hit& hit) const;

    // World bounds of all triangles (empty when there are none).
    const Bounds3f& bounds() const;
    // The largest side of any triangle's bounding box, in world units (0 without triangles):
    // the length scale of the triangle test's rounding error, which the shadow-ray offsets
    // scale with (shadow_rays.h).
    float triangleScale() const;
    size_t triangleCount() const;
    // Bytes Embree holds now (BVH, builder scratch), as its memory monitor reports them.
    int64_t memoryBytes() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace lucerna::raytrace
