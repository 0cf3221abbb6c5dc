// What the renderer's fragment programs read: the scene and the vertex stage's output, with
// the interpolation helpers they share. Used by the pipelines and the renderer (src/render).
#pragma once

#include <vector>

#include "raster/rasterizer.h"
#include "raster/vertex_stage.h"
#include "scene/scene.h"
#include "shading/illumination.h"

namespace lucerna::pipelines {

using raster::ColorL;
using raster::Fragments;
using simd::FloatL;
using Vec3L = shading::Vec3T<FloatL>;

// The vertex stage's output per object (src/raster/vertex_stage.h).
using raster::ObjectVertices;

// always_inline: with AVX2, GCC kept these two as calls in every fragment program (perf).
[[gnu::always_inline]] inline Vec3L interpolate(const Fragments& f, Vec3f a, Vec3f b, Vec3f c) {
    return {f.b0 * a.x + f.b1 * b.x + f.b2 * c.x, f.b0 * a.y + f.b1 * b.y + f.b2 * c.y,
            f.b0 * a.z + f.b1 * b.z + f.b2 * c.z};
}

// v/|v|, 0 for v = 0: 1/|v| from the 1/√x estimate and one Newton step (simd::rsqrt,
// ~2 ulp; a square root and a division cost ~15 cycles per 8 lanes on Zen 3, and the shading
// does two normalisations per pack). With AVX2 on the pack's two native halves, where the compare
// and select stay vector masks.
template <class F>
[[gnu::always_inline]] inline void normalizeLanes(F& x, F& y, F& z) {
    const F len2 = x * x + y * y + z * z;
    F inv = simd::rsqrt(len2);
    inv = simd::select(!(len2 > F(0.0f)), F(0.0f), inv);
    x *= inv;
    y *= inv;
    z *= inv;
}
[[gnu::always_inline]] inline Vec3L normalizeL(const Vec3L& v) {
    if constexpr (simd::kSplitKernels) {
        Vec3L out;
        for (int i = 0; i < simd::kParts; ++i) {
            simd::FloatH x = simd::part(v.x, i), y = simd::part(v.y, i), z = simd::part(v.z, i);
            normalizeLanes(x, y, z);
            simd::setPart(out.x, i, x);
            simd::setPart(out.y, i, y);
            simd::setPart(out.z, i, z);
        }
        return out;
    } else {
        Vec3L out = v;
        normalizeLanes(out.x, out.y, out.z);
        return out;
    }
}

[[gnu::always_inline]] inline Vec3L select(const simd::MaskL& m, const Vec3L& a, const Vec3L& b) {
    return {simd::select(m, a.x, b.x), simd::select(m, a.y, b.y), simd::select(m, a.z, b.z)};
}

// Reads of the fragments' triangles work on packed calls too (Fragments::runs: each run's
// triangle for its lanes), except triangle(), which is the first run's.
struct SceneView {
    const Scene* scene;
    const std::vector<ObjectVertices>* vertices;

    const Object& object(const Fragments& f) const { return scene->objects[f.triangle->drawId]; }
    const Material& material(const Fragments& f) const { return material(f.triangle->drawId); }
    const Material& material(uint32_t drawId) const {
        return scene->materials[size_t(scene->objects[drawId].material)];
    }
    const Bounds3f& worldBounds(uint32_t drawId) const { return (*vertices)[drawId].worldBounds; }
    const Mesh& mesh(const Fragments& f) const { return scene->meshes[size_t(object(f).mesh)]; }
    const ObjectVertices& data(const Fragments& f) const { return (*vertices)[f.triangle->drawId]; }
    const uint32_t* triangle(const Fragments& f) const { return f.triangle->vertices; }
    // An interpolated per-vertex attribute of the fragment's triangle.
    [[gnu::always_inline]] Vec3L attribute(const Fragments& f, const std::vector<Vec3f>& a) const {
        const uint32_t* idx = triangle(f);
        Vec3L v = interpolate(f, a[idx[0]], a[idx[1]], a[idx[2]]);
        if (f.runs.size() > 1) otherRuns(f, a, v);
        return v;
    }
    [[gnu::always_inline]] FloatL attribute(const Fragments& f, const std::vector<float>& a) const {
        const uint32_t* idx = triangle(f);
        FloatL v = f.b0 * a[idx[0]] + f.b1 * a[idx[1]] + f.b2 * a[idx[2]];
        if (f.runs.size() > 1) otherRuns(f, a, v);
        return v;
    }
    // Packed calls: the lanes of the runs after the first (out of line, flattened: the common
    // call has one triangle, and GCC would leave the simd operators here as calls otherwise).
    [[gnu::noinline]] LUCERNA_FLATTEN void otherRuns(const Fragments& f,
                                                     const std::vector<Vec3f>& a, Vec3L& v) const {
        for (size_t r = 1; r < f.runs.size(); ++r) {
            const uint32_t* idx = f.runs[r].triangle->vertices;
            v = select(f.runs[r].lanes, interpolate(f, a[idx[0]], a[idx[1]], a[idx[2]]), v);
        }
    }
    [[gnu::noinline]] LUCERNA_FLATTEN void otherRuns(const Fragments& f,
                                                     const std::vector<float>& a, FloatL& v) const {
        for (size_t r = 1; r < f.runs.size(); ++r) {
            const uint32_t* idx = f.runs[r].triangle->vertices;
            v = simd::select(f.runs[r].lanes,
                             f.b0 * a[idx[0]] + f.b1 * a[idx[1]] + f.b2 * a[idx[2]], v);
        }
    }
    // The triangle's face normal (not normalised: the cross product of its world-space edges),
    // as forward shading hands it to the shadow techniques.
    Vec3L faceNormal(const Fragments& f) const {
        const std::vector<Vec3f>& p = data(f).positions;
        const auto of = [&](const raster::TriangleSetup& t) {
            const uint32_t* idx = t.vertices;
            return shading::broadcast<FloatL>(cross(p[idx[1]] - p[idx[0]], p[idx[2]] - p[idx[0]]));
        };
        Vec3L n = of(*f.triangle);
        for (size_t r = 1; r < f.runs.size(); ++r)
            n = select(f.runs[r].lanes, of(*f.runs[r].triangle), n);
        return n;
    }
    // The interpolated, renormalised world normal, flipped to face the viewer on back faces.
    [[gnu::always_inline]] Vec3L normal(const Fragments& f) const {
        Vec3L v = normalizeL(attribute(f, data(f).normals));
        if (!f.frontFacing) v = {-v.x, -v.y, -v.z};
        return v;
    }
};

}  // namespace lucerna::pipelines
