// Vertex stage: object-space positions to clip space, stored SoA (one array per coordinate) for
// the geometry stage. Parallel over fixed chunks of vertices.
#pragma once

#include <span>

#include "core/aligned.h"
#include "core/parallel.h"
#include "math/transform.h"

namespace lucerna::raster {

struct ClipVertices {
    AlignedVector<float> x, y, z, w;
    size_t size() const { return x.size(); }
    void resize(size_t n) {
        x.resize(n);
        y.resize(n);
        z.resize(n);
        w.resize(n);
    }
    Vec4f operator[](size_t i) const { return {x[i], y[i], z[i], w[i]}; }
};

// out[i] = clipFromObject · (positions[i], 1).
void transformToClip(const ThreadPool& pool, const Mat4f& clipFromObject,
                     std::span<const Vec3f> positions, ClipVertices& out);

// The same for the vertices [begin, end) only, on the calling thread, into `out` already sized
// (the renderer's vertex stage runs one parallel loop over the vertices of all its objects).
void transformToClipRange(const Mat4f& clipFromObject, std::span<const Vec3f> positions,
                          size_t begin, size_t end, ClipVertices& out);

}  // namespace lucerna::raster
