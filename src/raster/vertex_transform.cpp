#include "raster/vertex_transform.h"

namespace lucerna::raster {

void transformToClipRange(const Mat4f& m, std::span<const Vec3f> positions, size_t begin,
                          size_t end, ClipVertices& out) {
    float* __restrict ox = out.x.data();
    float* __restrict oy = out.y.data();
    float* __restrict oz = out.z.data();
    float* __restrict ow = out.w.data();
    const Vec3f* p = positions.data();
    for (size_t i = begin; i < end; ++i) {
        const Vec3f v = p[i];
        ox[i] = m.m[0][0] * v.x + m.m[0][1] * v.y + m.m[0][2] * v.z + m.m[0][3];
        oy[i] = m.m[1][0] * v.x + m.m[1][1] * v.y + m.m[1][2] * v.z + m.m[1][3];
        oz[i] = m.m[2][0] * v.x + m.m[2][1] * v.y + m.m[2][2] * v.z + m.m[2][3];
        ow[i] = m.m[3][0] * v.x + m.m[3][1] * v.y + m.m[3][2] * v.z + m.m[3][3];
    }
}

void transformToClip(const ThreadPool& pool, const Mat4f& m, std::span<const Vec3f> positions,
                     ClipVertices& out) {
    out.resize(positions.size());
    pool.parallelFor(int64_t(positions.size()), 1 << 15, [&](int64_t begin, int64_t end) {
        transformToClipRange(m, positions, size_t(begin), size_t(end), out);
    });
}

}  // namespace lucerna::raster
