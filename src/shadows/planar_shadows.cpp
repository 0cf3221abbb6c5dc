// Planar projected shadows (the technique is documented in planar_shadows.h and
// docs/techniques/planar-shadows.md).
#include "shadows/planar_shadows.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/timer.h"

namespace lucerna::shadows {

namespace {

constexpr float kPlanarTolerance = 1e-5f;  // relative to the mesh's bounding-box diagonal

float dot4(Vec4f a, Vec4f b) {
    return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
}

}  // namespace

Mat4f planarProjection(Vec4f plane, Vec4f light) {
    const float pl = dot4(plane, light);
    const float P[4] = {plane.x, plane.y, plane.z, plane.w};
    const float L[4] = {light.x, light.y, light.z, light.w};
    Mat4f m;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) m.m[i][j] = (i == j ? pl : 0.0f) - L[i] * P[j];
    return m;
}

MeshPlane detectPlane(const Mesh& mesh) {
    MeshPlane p;
    p.fingerprint = mesh.fingerprint();
    // The plane of the largest triangle (the best-conditioned normal).
    float best = 0.0f;
    Vec3f a0{0, 0, 0};
    for (size_t t = 0; t < mesh.triangleCount(); ++t) {
        const Vec3f a = mesh.positions[mesh.indices[3 * t]],
                    b = mesh.positions[mesh.indices[3 * t + 1]],
                    c = mesh.positions[mesh.indices[3 * t + 2]];
        const Vec3f n = cross(b - a, c - a);
        const float area = length(n);
        if (area > best) best = area, p.normal = n * (1.0f / area), a0 = a;
    }
    if (!(best > 0.0f)) return p;
    p.d = -dot(p.normal, a0);
    const float tolerance = kPlanarTolerance * length(mesh.bounds().extent());
    for (const Vec3f& v : mesh.positions)
        if (std::abs(dot(p.normal, v) + p.d) > tolerance) return p;
    p.planar = true;
    return p;
}

void PlanarShadows::computeMask(const ScreenInputs& frame, int source, std::span<float> out) {
    Timer totalTimer;
    stats_ = {};
    const Scene& scene = frame.scene;
    const CameraSamples& samples = frame.samples;
    if (frame.target.width() != samples.width || frame.target.height() != samples.height)
        fail("planar shadows: target is {}×{}, the samples {}×{}", frame.target.width(),
             frame.target.height(), samples.width, samples.height);
    if (!beginMask("planar shadows", frame, source, out)) return;
    const Vec4f light = homogeneousPosition(scene.lights[size_t(source)], source, "planar shadows");
    const Vec3f lightXyz{light.x, light.y, light.z};
    const size_t objects = scene.objects.size();

    // World positions of every object (the casters) and the planes of the planar meshes.
    if (planes_.size() < scene.meshes.size()) {
        planes_.resize(scene.meshes.size());
        planeValid_.resize(scene.meshes.size(), 0);
    }
    world_.resize(objects);
    for (size_t o = 0; o < objects; ++o) {
        const Object& obj = scene.objects[o];
        if (obj.mesh < 0 || size_t(obj.mesh) >= scene.meshes.size())
            fail("planar shadows: object {} uses mesh {} ({} meshes)", o, obj.mesh,
                 scene.meshes.size());
        const Mesh& mesh = scene.meshes[size_t(obj.mesh)];
        world_[o].resize(mesh.positions.size());
        for (size_t i = 0; i < mesh.positions.size(); ++i)
            world_[o][i] = obj.worldFromObject.point(mesh.positions[i]);
        MeshPlane& plane = planes_[size_t(obj.mesh)];
        if (!planeValid_[size_t(obj.mesh)] || plane.fingerprint != mesh.fingerprint()) {
            plane = detectPlane(mesh);
            planeValid_[size_t(obj.mesh)] = 1;
        }
    }
    const Bounds3f bounds = scene.bounds();
    const float coplanar = 1e-5f * (bounds.empty() ? 1.0f : length(bounds.extent()));

    using raster::CompareFunc;
    // The receiver's visible pixels → 1.
    auto mark = raster::PassState::stencilOnly(CompareFunc::LessEqual, CompareFunc::Always, 1);
    mark.stencil.front.pass = mark.stencil.back.pass = raster::StencilOp::Replace;
    // Projected casters: 1 → 2, once per pixel.
    auto darken = raster::PassState::stencilOnly(CompareFunc::Always, CompareFunc::Equal, 1);
    darken.stencil.front.pass = darken.stencil.back.pass = raster::StencilOp::IncrementClamp;

    for (size_t r = 0; r < objects; ++r) {
        const Object& obj = scene.objects[r];
        const Mesh& mesh = scene.meshes[size_t(obj.mesh)];
        const Material& material = scene.materials[size_t(obj.material)];
        const MeshPlane& mp = planes_[size_t(obj.mesh)];
        if (!mp.planar) {
            ++stats_.nonPlanar;
            continue;
        }
        if (material.transparent()) continue;  // not in the camera pass
        // The receiver's plane in world space, oriented so that π·L > 0.
        Vec3f n = normalize(normalMatrix(obj.worldFromObject).vector(mp.normal));
        const Vec3f onPlane = obj.worldFromObject.point(mp.normal * -mp.d);
        Vec4f plane{n.x, n.y, n.z, -dot(n, onPlane)};
        float height = dot4(plane, light);
        if (height < 0.0f) {
            plane = {-plane.x, -plane.y, -plane.z, -plane.w};
            n = n * -1.0f;
            height = -height;
        }
        if (!(height > 0.0f)) continue;  // the light lies in the plane: grazing, nothing cast
        ++stats_.receivers;
        const Mat4f clipFromWorld = frame.clipFromWorld;
        const Mat4f shadowFromWorld = clipFromWorld * planarProjection(plane, light);

        // Clip every other object's triangles to 0 ≤ π·X (≤ π·L for a local light), project.
        projected_.resize(0);
        projectedIndices_.clear();
        auto emit = [&](Vec3f p) {
            const Vec4f c = shadowFromWorld * Vec4f{p.x, p.y, p.z, 1.0f};
            projected_.x.push_back(c.x);
            projected_.y.push_back(c.y);
            projected_.z.push_back(c.z);
            projected_.w.push_back(c.w);
        };
        for (size_t o = 0; o < objects; ++o) {
            if (o == r) continue;
            const Mesh& caster = scene.meshes[size_t(scene.objects[o].mesh)];
            const std::vector<Vec3f>& wp = world_[o];
            for (size_t t = 0; t < caster.triangleCount(); ++t) {
                Vec3f poly[2][5];
                int count = 3;
                float smax = 0.0f;
                for (int k = 0; k < 3; ++k) {
                    poly[0][k] = wp[caster.indices[3 * t + size_t(k)]];
                    smax = std::max(smax, std::abs(dot(n, poly[0][k]) + plane.w));
                }
                if (smax <= coplanar) continue;  // in the plane: it is part of the receiver
                int src = 0;
                for (int side = 0; side < (light.w != 0.0f ? 2 : 1) && count >= 3; ++side) {
                    // side 0: distance above the plane ≥ 0; side 1: below the light's height.
                    auto dist = [&](Vec3f p) {
                        const float s = dot(n, p) + plane.w;
                        return side == 0 ? s : height - s;
                    };
                    int m = 0;
                    for (int i = 0; i < count; ++i) {
                        const Vec3f a = poly[src][i], b = poly[src][(i + 1) % count];
                        const float da = dist(a), db = dist(b);
                        if (da >= 0.0f) poly[src ^ 1][m++] = a;
                        if ((da >= 0.0f) != (db >= 0.0f))
                            poly[src ^ 1][m++] = a + (b - a) * (da / (da - db));
                    }
                    count = m;
                    src ^= 1;
                }
                if (count < 3) continue;
                const auto base = uint32_t(projected_.x.size());
                for (int i = 0; i < count; ++i) emit(poly[src][i]);
                for (int i = 1; i + 1 < count; ++i)
                    projectedIndices_.insert(projectedIndices_.end(),
                                             {base, base + uint32_t(i), base + uint32_t(i) + 1});
            }
        }
        stats_.projectedTriangles += projectedIndices_.size() / 3;

        // Stencil: mark the receiver, darken once.
        frame.target.clearStencil(0);
        raster::transformToClip(frame.pool, clipFromWorld * obj.worldFromObject, mesh.positions,
                                receiver_);
        raster::DrawCall d;
        d.vertices = &receiver_;
        d.indices = mesh.indices;
        d.cull = material.doubleSided ? raster::CullMode::None : raster::CullMode::Back;
        d.drawId = uint32_t(r);
        frame.rasterizer.draw(frame.pool, std::span(&d, 1), mark, raster::DepthOnlyProgram{},
                              frame.target);
        if (!projectedIndices_.empty()) {
            raster::DrawCall p;
            p.vertices = &projected_;
            p.indices = projectedIndices_;
            p.cull = raster::CullMode::None;
            p.drawId = uint32_t(r);
            frame.rasterizer.draw(frame.pool, std::span(&p, 1), darken, raster::DepthOnlyProgram{},
                                  frame.target);
        }

        // Darkened → 0; the receiver seen from the side away from the light → 0.
        const int width = samples.width;
        frame.pool.parallelFor(samples.height, 8, [&](int64_t y0, int64_t y1) {
            for (int64_t y = y0; y < y1; ++y)
                for (int x = 0; x < width; ++x) {
                    const uint8_t s = frame.target.stencilAt(x, int(y));
                    if (s == 0) continue;
                    const size_t i = size_t(y) * size_t(width) + size_t(x);
                    const Vec3f towards =
                        light.w == 0.0f ? lightXyz : lightXyz - samples.position[i];
                    if (s == 2 || dot(samples.normal[i], towards) <= 0.0f) out[i] = 0.0f;
                }
        });
    }
    stats_.totalMs = totalTimer.elapsedMs();
}

}  // namespace lucerna::shadows
