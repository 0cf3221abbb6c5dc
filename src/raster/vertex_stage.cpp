#include "raster/vertex_stage.h"

#include <algorithm>

#include "simd/simd.h"

namespace lucerna::raster {

namespace {

// One object's share of the vertex stage: its vertices are [begin, end) of the frame's.
struct VertexJob {
    size_t object;
    Mat4f clipFromObject, normalMatrix;
    size_t begin, end;
};

// World-space positions and unit normals of vertices [b, e) of one object (normals (0, 0, 1)
// where the mesh has none), FloatH::size() vertices at a time, the last group padded: every
// vertex gets the same arithmetic wherever the parallel loop cuts the range (the scalar
// division and square root per vertex were the vertex stage's cost).
void worldPositionsAndNormals(const Mat4f& w, const Mat4f& nm, const Mesh& mesh, size_t b, size_t e,
                              ObjectVertices& ov) {
    using simd::FloatH;
    constexpr size_t kW = FloatH::size();
    const bool hasNormals = mesh.normals.size() == mesh.positions.size();
    for (size_t v = b; v < e; v += kW) {
        const size_t n = std::min(kW, e - v);
        const auto at = [&](const std::vector<Vec3f>& a, size_t i) {
            return a[v + std::min(i, n - 1)];  // the padding repeats the last vertex
        };
        const FloatH px([&](auto i) { return at(mesh.positions, i).x; }),
            py([&](auto i) { return at(mesh.positions, i).y; }),
            pz([&](auto i) { return at(mesh.positions, i).z; });
        const FloatH wx = w.m[0][0] * px + w.m[0][1] * py + w.m[0][2] * pz + w.m[0][3];
        const FloatH wy = w.m[1][0] * px + w.m[1][1] * py + w.m[1][2] * pz + w.m[1][3];
        const FloatH wz = w.m[2][0] * px + w.m[2][1] * py + w.m[2][2] * pz + w.m[2][3];
        FloatH qx(0.0f), qy(0.0f), qz(1.0f);
        if (hasNormals) {
            qx = FloatH([&](auto i) { return at(mesh.normals, i).x; });
            qy = FloatH([&](auto i) { return at(mesh.normals, i).y; });
            qz = FloatH([&](auto i) { return at(mesh.normals, i).z; });
        }
        FloatH nx = nm.m[0][0] * qx + nm.m[0][1] * qy + nm.m[0][2] * qz;
        FloatH ny = nm.m[1][0] * qx + nm.m[1][1] * qy + nm.m[1][2] * qz;
        FloatH nz = nm.m[2][0] * qx + nm.m[2][1] * qy + nm.m[2][2] * qz;
        // normalize(): the zero vector stays zero.
        const FloatH len2 = nx * nx + ny * ny + nz * nz;
        const FloatH inv = FloatH(1.0f) / simd::sqrt(len2);
        const auto positive = len2 > FloatH(0.0f);
        nx = simd::select(positive, nx * inv, FloatH(0.0f));
        ny = simd::select(positive, ny * inv, FloatH(0.0f));
        nz = simd::select(positive, nz * inv, FloatH(0.0f));
        for (size_t i = 0; i < n; ++i) {
            ov.positions[v + i] = {wx[i], wy[i], wz[i]};
            ov.normals[v + i] = {nx[i], ny[i], nz[i]};
        }
    }
}

// Clip-space positions of every job's vertices, and with `world` their world-space positions
// and unit normals, in one parallel loop over the frame's vertices (chunks may span objects).
void transformVertices(const ThreadPool& pool, const Scene& scene, std::span<const VertexJob> jobs,
                       bool world, std::vector<ObjectVertices>& out) {
    if (jobs.empty()) return;
    pool.parallelFor(int64_t(jobs.back().end), 1 << 12, [&](int64_t begin, int64_t end) {
        auto job = std::upper_bound(jobs.begin(), jobs.end(), size_t(begin),
                                    [](size_t v, const VertexJob& j) { return v < j.end; });
        for (; job != jobs.end() && job->begin < size_t(end); ++job) {
            const Object& o = scene.objects[job->object];
            const Mesh& mesh = scene.meshes[size_t(o.mesh)];
            ObjectVertices& ov = out[job->object];
            const size_t b = std::max(job->begin, size_t(begin)) - job->begin;
            const size_t e = std::min(job->end, size_t(end)) - job->begin;
            transformToClipRange(job->clipFromObject, mesh.positions, b, e, ov.clip);
            if (world)
                worldPositionsAndNormals(o.worldFromObject, job->normalMatrix, mesh, b, e, ov);
        }
    });
}

// Orders transparent draws far to near by the view depth of their world bounds' centre, the
// classic painter's sort per object (triangles inside one object keep mesh order). Ties keep
// scene order, so the result is deterministic.
void sortBackToFront(std::span<const ObjectVertices> vertices, const Camera& camera,
                     std::vector<DrawCall>& draws) {
    const Mat4f viewFromWorld = camera.viewFromWorld();
    auto depth = [&](const DrawCall& d) {
        return -viewFromWorld.point(vertices[d.drawId].worldBounds.center()).z;
    };
    std::stable_sort(draws.begin(), draws.end(),
                     [&](const auto& a, const auto& b) { return depth(a) > depth(b); });
}

}  // namespace

bool outsideViewVolume(const Mat4f& clipFromWorld, const Bounds3f& b) {
    if (b.empty()) return true;
    unsigned all = 0x3f;  // bit k: every corner so far is outside plane k
    for (int c = 0; c < 8 && all; ++c) {
        const Vec3f p = b.corner(c);
        const Vec4f q = clipFromWorld * Vec4f{p.x, p.y, p.z, 1.0f};
        const unsigned out = unsigned(q.x < -q.w) | unsigned(q.x > q.w) << 1 |
                             unsigned(q.y < -q.w) << 2 | unsigned(q.y > q.w) << 3 |
                             unsigned(q.z < -q.w) << 4 | unsigned(q.z > q.w) << 5;
        all &= out;
    }
    return all != 0;
}

void VertexStage::run(const ThreadPool& pool, const VertexStageInputs& in) {
    const Scene& scene = in.scene;
    stats = {};
    vertices.resize(scene.objects.size());
    draws.clear();
    transparentDraws.clear();
    visible_.clear();
    // First the objects the view volume keeps, then their vertices in one parallel loop (a
    // scene of many small objects would run serially object by object otherwise).
    pool.parallelFor(int64_t(scene.objects.size()), 1, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) {
            const Object& o = scene.objects[size_t(i)];
            ObjectVertices& ov = vertices[size_t(i)];
            ov.objectBounds = scene.meshes[size_t(o.mesh)].bounds();
            ov.worldBounds = transformBounds(o.worldFromObject, ov.objectBounds);
        }
    });
    std::vector<VertexJob> jobs;
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        const Mesh& mesh = scene.meshes[size_t(o.mesh)];
        ObjectVertices& ov = vertices[i];
        // View-frustum culling per object: one wholly outside a plane of the view volume draws
        // nothing, so it skips the vertex stage and triangle set-up (the image is the same).
        if (in.cull && outsideViewVolume(in.clipFromWorld, ov.worldBounds)) {
            ++stats.objectsCulled;
            stats.trianglesCulled += mesh.triangleCount();
            continue;
        }
        const size_t nv = mesh.positions.size();
        ov.clip.resize(nv);
        if (in.worldVertices) {
            ov.normals.resize(nv);
            ov.positions.resize(nv);
        }
        jobs.push_back({i, in.clipFromWorld * o.worldFromObject, normalMatrix(o.worldFromObject),
                        jobs.empty() ? 0 : jobs.back().end, 0});
        jobs.back().end = jobs.back().begin + nv;
    }
    transformVertices(pool, scene, jobs, in.worldVertices, vertices);
    for (const VertexJob& job : jobs) {
        const size_t i = job.object;
        const Object& o = scene.objects[i];
        const Material& m = scene.materials[size_t(o.material)];
        visible_.push_back(i);
        DrawCall draw;
        draw.vertices = &vertices[i].clip;
        draw.indices = scene.meshes[size_t(o.mesh)].indices;
        draw.cull = m.doubleSided ? CullMode::None : CullMode::Back;
        draw.drawId = uint32_t(i);
        // Colour views blend transparent objects after the opaque ones; the other debug views
        // show every surface as opaque.
        if (in.blendTransparent && m.transparent())
            transparentDraws.push_back(draw);
        else
            draws.push_back(draw);
    }
    sortBackToFront(vertices, in.camera, transparentDraws);
}

}  // namespace lucerna::raster
