#include "pipelines/vertex_lighting.h"

#include <algorithm>

namespace lucerna::pipelines {

namespace {

// Lights `count` surface points of one material in packs of 16 (the vertex stage of Gouraud
// and flat shading): fetch(i, p, n) gives point i's world position and normal. Writes the sums
// the view shows to `colors`; with `split` (a textured material, see lit_program.h) `colors`
// gets ambient + diffuse and `specular` the specular sum, emission is left to the fragments.
template <class Fetch>
void litPoints(const ThreadPool& pool, size_t count, const Material& m, const ShadingContext& ctx,
               const Fetch& fetch, bool split, std::vector<Color3f>& colors,
               std::vector<Color3f>& specular) {
    colors.resize(count);
    specular.resize(split ? count : 0);
    const TermSelection& sel = ctx.terms;
    const int64_t packs = int64_t((count + simd::kLanes - 1) / simd::kLanes);
    pool.parallelFor(packs, 64, [&](int64_t begin, int64_t end) {
        for (int64_t pack = begin; pack < end; ++pack) {
            const size_t base = size_t(pack) * simd::kLanes;
            Vec3f p[simd::kLanes], n[simd::kLanes];
            for (int i = 0; i < simd::kLanes; ++i)
                fetch(std::min(base + size_t(i), count - 1), p[i], n[i]);
            auto lanes = [&](const Vec3f* v) {
                return Vec3L{FloatL([&](auto i) { return v[i].x; }),
                             FloatL([&](auto i) { return v[i].y; }),
                             FloatL([&](auto i) { return v[i].z; })};
            };
            const FloatL laneIndex([](auto i) { return float(i); });
            const simd::MaskL active = laneIndex < float(count - base);
            const Vec3L lp = lanes(p), ln = lanes(n);
            const shading::SurfaceT<FloatL> surf = surface(m, lp, ln, ctx);
            // Gouraud and flat: shadows at the lit points (vertices with their normals, or
            // centroids with the face normal), interpolated or held like the colours.
            const shading::ShadeTerms<FloatL> t =
                ctx.shadows
                    ? shading::shade(surf, ctx.sceneAmbient, ctx.lights, ctx.specular, active,
                                     shading::LightLoop::Interleaved4,
                                     shadows::PackShadow{ctx.shadows, ctx.lights, &lp, &ln, active})
                    : shading::shade(surf, ctx.sceneAmbient, ctx.lights, ctx.specular, active);
            const FloatL zero(0.0f);
            Vec3L c{zero, zero, zero}, s{zero, zero, zero};
            if (split) {
                if (sel.ambient) c = c + t.ambient;
                if (sel.diffuse) c = c + t.diffuse;
                if (sel.specular) s = t.specular;
            } else {
                c = ctx.selected(t);
            }
            for (int i = 0; i < simd::kLanes && base + size_t(i) < count; ++i) {
                colors[base + size_t(i)] = {c.x[i], c.y[i], c.z[i]};
                if (split) specular[base + size_t(i)] = {s.x[i], s.y[i], s.z[i]};
            }
        }
    });
}

}  // namespace

void lightVertices(const ThreadPool& pool, const Scene& scene, const RenderSettings& settings,
                   const ShadingContext& ctx, std::span<const size_t> objects,
                   std::vector<ObjectVertices>& vertices) {
    if (settings.shading == ShadingMode::Phong) return;
    for (const size_t i : objects) {
        const Object& o = scene.objects[i];
        const Mesh& mesh = scene.meshes[size_t(o.mesh)];
        const Material& material = scene.materials[size_t(o.material)];
        ObjectVertices& ov = vertices[i];
        const size_t nv = mesh.positions.size();
        const bool split = hasMaps(material);  // see lit_program.h
        // OpenGL clamps lit colours to [0, 1] before interpolation (GL 2.1 §2.14.6).
        const auto clampLit = [&](std::vector<Color3f>& colors) {
            if (settings.clampVertexColors)
                for (Color3f& c : colors) c = min(max(c, Color3f(0.0f)), Color3f(1.0f));
        };
        // Double-sided materials are lit on both sides (the back with the normals flipped).
        const int sides = material.doubleSided ? 2 : 1;
        ov.lit[1] = {};
        const auto litSides = [&](size_t count, const auto& fetch) {
            for (int side = 0; side < sides; ++side) {
                const float flip = side == 0 ? 1.0f : -1.0f;
                litPoints(
                    pool, count, material, ctx,
                    [&](size_t k, Vec3f& p, Vec3f& n) {
                        fetch(k, p, n);
                        n = n * flip;
                    },
                    split, ov.lit[side].colors, ov.lit[side].specular);
                clampLit(ov.lit[side].colors);
                clampLit(ov.lit[side].specular);
            }
        };
        if (settings.shading == ShadingMode::Gouraud) {
            litSides(nv, [&](size_t v, Vec3f& p, Vec3f& n) {
                p = ov.positions[v];
                n = ov.normals[v];
            });
            if (ctx.fogged() && ctx.vertexFog) {
                ov.vertexFog.resize(nv);
                for (size_t v = 0; v < nv; ++v) {
                    const Vec3f& p = ov.positions[v];
                    ov.vertexFog[v] = ctx.fogFactor(shading::Vec3T<float>{p.x, p.y, p.z});
                }
            }
        } else if (settings.shading == ShadingMode::Flat) {
            const uint32_t* idx = mesh.indices.data();
            const bool lastVertex = settings.flatPoint == FlatPoint::LastVertex;
            litSides(mesh.triangleCount(), [&](size_t t, Vec3f& p, Vec3f& n) {
                if (lastVertex) {  // OpenGL's provoking vertex: the third, with its own normal
                    p = ov.positions[idx[3 * t + 2]];
                    n = ov.normals[idx[3 * t + 2]];
                    return;
                }
                const Vec3f a = ov.positions[idx[3 * t]], b = ov.positions[idx[3 * t + 1]],
                            c = ov.positions[idx[3 * t + 2]];
                p = (a + b + c) * (1.0f / 3.0f);
                n = normalize(cross(b - a, c - a));
            });
        }
    }
}

}  // namespace lucerna::pipelines
