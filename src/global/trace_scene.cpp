#include "global/trace_scene.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/timer.h"
#include "pipelines/material_maps.h"
#include "pipelines/vertex_lighting.h"
#include "shading/texture_mapping.h"

namespace lucerna::global {

namespace {

bool mirrors(const Mat4f& m) {
    const Vec3f x{m(0, 0), m(1, 0), m(2, 0)}, y{m(0, 1), m(1, 1), m(2, 1)},
        z{m(0, 2), m(1, 2), m(2, 2)};
    return dot(cross(x, y), z) < 0;
}

Vec3L lanes(const Vec3f* v) {
    return {FloatL([&](auto i) { return v[i].x; }), FloatL([&](auto i) { return v[i].y; }),
            FloatL([&](auto i) { return v[i].z; })};
}
FloatL lanes(const float* v) {
    return FloatL([&](auto i) { return v[i]; });
}
MaskL laneMask(const bool* b) {
    return FloatL([&](auto i) { return b[i] ? 1.0f : 0.0f; }) > FloatL(0.0f);
}
Vec3f laneOf(const Vec3L& v, int i) {
    return {v.x[i], v.y[i], v.z[i]};
}

}  // namespace

TraceScene::TraceScene(const Scene& scene, const RenderSettings& settings, const Camera& camera,
                       const std::vector<shading::MipTexture>& textures, const ThreadPool& pool)
    : scene_(&scene), settings_(settings), camera_(camera) {
    Timer timer;
    const float aspect = float(settings.width) / float(settings.height);
    // Every object's world vertices (no culling: secondary rays see what the camera does not).
    vertexStage_.run(pool, {scene, camera, camera.clipFromWorld(aspect), true, false, false});
    // Whitted and distributed ray tracing let shadow rays through transmissive surfaces (they
    // do not follow light through glass); the path tracer's glass blocks them, and its
    // caustics come from the paths that find the light through it.
    shadows_.build(scene, settings.shadowOptions, pool, settings.method == RenderMethod::Path);
    lights_ = shading::prepareLights(scene.lights, settings.shadowOptions.areaSamples);
    ctx_ = pipelines::shadingContext(scene, settings, camera, lights_, textures);
    ctx_.shadows = &shadows_;
    ctx_.frameWidth = ctx_.frameHeight = 0;  // no screen-space technique: lanes pass −1
    std::vector<size_t> all(scene.objects.size());
    std::iota(all.begin(), all.end(), size_t(0));
    pipelines::lightVertices(pool, scene, settings, ctx_, all, vertexStage_.vertices);
    mirrored_.resize(scene.objects.size());
    for (size_t i = 0; i < scene.objects.size(); ++i)
        mirrored_[i] = mirrors(scene.objects[i].worldFromObject);
    buildMs_ = timer.elapsedMs();
}

SurfaceHits TraceScene::surfaceAt(const RayL& rays, const HitL& hits, const MaskL& active,
                                  const RayDifferentialsL* diff) const {
    constexpr int L = simd::kLanes;
    const Scene& scene = *scene_;
    const ShadingMode mode = settings_.shading;
    SurfaceHits out;
    alignas(64) Vec3f p[L], n[L], ng[L], dPx[L], dPy[L];
    alignas(64) float u[L], v[L], dudx[L], dvdx[L], dudy[L], dvdy[L], fog[L], dist[L];
    alignas(64) Vec3f mA[L], mD[L], mS[L], mE[L], lit[L], litSpec[L];
    alignas(64) float h[L], refl[L], opac[L], ior[L];
    bool hit[L], front[L], entering[L];
    int material[L];
    const uint32_t activeBits = simd::bitsFromMask(active);
    for (int i = 0; i < L; ++i) {
        hit[i] = ((activeBits >> i) & 1u) && hits.object[i] >= 0;
        p[i] = n[i] = ng[i] = dPx[i] = dPy[i] = mA[i] = mD[i] = mS[i] = mE[i] = lit[i] =
            litSpec[i] = Vec3f{0};
        u[i] = v[i] = dudx[i] = dvdx[i] = dudy[i] = dvdy[i] = dist[i] = 0;
        fog[i] = 1, h[i] = 0, refl[i] = 0, opac[i] = 1, ior[i] = 1;
        front[i] = entering[i] = true;
        material[i] = -1;
        if (!hit[i]) continue;
        const int o = hits.object[i], tri = hits.triangle[i];
        const Object& object = scene.objects[size_t(o)];
        const Mesh& mesh = scene.meshes[size_t(object.mesh)];
        const raster::ObjectVertices& ov = vertexStage_.vertices[size_t(o)];
        const Material& m = scene.materials[size_t(object.material)];
        const uint32_t* idx = mesh.indices.data() + 3 * size_t(tri);
        const float b1 = hits.u[i], b2 = hits.v[i], b0 = 1.0f - b1 - b2;
        const Vec3f P0 = ov.positions[idx[0]], P1 = ov.positions[idx[1]], P2 = ov.positions[idx[2]];
        const Vec3f D = laneOf(rays.direction, i);
        p[i] = P0 * b0 + P1 * b1 + P2 * b2;
        const Vec3f e1 = P1 - P0, e2 = P2 - P0, N = cross(e1, e2);
        const float n2 = dot(N, N);
        const Vec3f face = n2 > 0 ? N * (1.0f / std::sqrt(n2)) : Vec3f{0, 0, 1};
        front[i] = dot(face, D) < 0;
        Vec3f vn = ov.normals[idx[0]] * b0 + ov.normals[idx[1]] * b1 + ov.normals[idx[2]] * b2;
        vn = dot(vn, vn) > 0 ? normalize(vn) : face;
        entering[i] = dot(vn, D) < 0;
        ng[i] = front[i] ? face : -face;
        n[i] = mode == ShadingMode::Flat ? ng[i] : front[i] ? vn : -vn;
        dist[i] = hits.t[i] * length(D);
        material[i] = object.material;
        mA[i] = m.ambient, mD[i] = m.diffuse, mS[i] = m.specular, mE[i] = m.emission;
        h[i] = m.shininess, refl[i] = m.reflectivity, opac[i] = m.opacity, ior[i] = m.ior;

        // Gouraud and flat: the raster path's lit colours of this side.
        if (mode != ShadingMode::Phong) {
            const raster::ObjectVertices::LitSide& side = ov.litSide(front[i]);
            const bool split = !side.specular.empty();
            if (mode == ShadingMode::Gouraud) {
                lit[i] =
                    side.colors[idx[0]] * b0 + side.colors[idx[1]] * b1 + side.colors[idx[2]] * b2;
                if (split)
                    litSpec[i] = side.specular[idx[0]] * b0 + side.specular[idx[1]] * b1 +
                                 side.specular[idx[2]] * b2;
                if (!ov.vertexFog.empty())
                    fog[i] = ov.vertexFog[idx[0]] * b0 + ov.vertexFog[idx[1]] * b1 +
                             ov.vertexFog[idx[2]] * b2;
            } else {
                lit[i] = side.colors[size_t(tri)];
                if (split) litSpec[i] = side.specular[size_t(tri)];
            }
        }

        // The ray differentials transferred to the triangle's plane, as barycentric
        // derivatives (texture coordinates and their derivatives).
        float db1x = 0, db2x = 0, db1y = 0, db2y = 0;
        if (diff && n2 > 0) {
            const float t = hits.t[i];
            const float dn = dot(D, N);
            const auto transfer = [&](Vec3f dO, Vec3f dD) {
                Vec3f dP = dO + dD * t;
                if (std::abs(dn) > 0) dP = dP - D * (dot(dP, N) / dn);
                return dP;
            };
            dPx[i] = transfer(laneOf(diff->dOdx, i), laneOf(diff->dDdx, i));
            dPy[i] = transfer(laneOf(diff->dOdy, i), laneOf(diff->dDdy, i));
            const Vec3f c1 = cross(e2, N) * (1.0f / n2), c2 = cross(N, e1) * (1.0f / n2);
            db1x = dot(dPx[i], c1), db2x = dot(dPx[i], c2);
            db1y = dot(dPy[i], c1), db2y = dot(dPy[i], c2);
        }
        if (!pipelines::hasMaps(m)) continue;
        if (m.mapping == TextureMapping::Uv) {
            if (mesh.uvs.size() != mesh.positions.size()) {
                material[i] = -1;  // no texture space: the maps are ignored (factor 1)
                continue;
            }
            const Vec2f a = mesh.uvs[idx[0]], b = mesh.uvs[idx[1]], c = mesh.uvs[idx[2]];
            u[i] = a.x * b0 + b.x * b1 + c.x * b2;
            v[i] = a.y * b0 + b.y * b1 + c.y * b2;
            dudx[i] = (b.x - a.x) * db1x + (c.x - a.x) * db2x;
            dvdx[i] = (b.y - a.y) * db1x + (c.y - a.y) * db2x;
            dudy[i] = (b.x - a.x) * db1y + (c.x - a.x) * db2y;
            dvdy[i] = (b.y - a.y) * db1y + (c.y - a.y) * db2y;
        } else {
            const Vec3f q0 = mesh.positions[idx[0]], q1 = mesh.positions[idx[1]],
                        q2 = mesh.positions[idx[2]];
            Vec3f on{0, 0, 0};
            if (mesh.normals.size() == mesh.positions.size())
                on = mesh.normals[idx[0]] * b0 + mesh.normals[idx[1]] * b1 +
                     mesh.normals[idx[2]] * b2;
            const auto at = [&](float c1, float c2) {
                const Vec3f q = q0 * (1.0f - c1 - c2) + q1 * c1 + q2 * c2;
                return shading::mapUv(m.mapping, shading::broadcast<float>(q),
                                      shading::broadcast<float>(on), ov.objectBounds);
            };
            const shading::UvT<float> c = at(b1, b2), x = at(b1 + db1x, b2 + db2x),
                                      y = at(b1 + db1y, b2 + db2y);
            u[i] = c.u, v[i] = c.v;
            dudx[i] = x.u - c.u, dvdx[i] = x.v - c.v, dudy[i] = y.u - c.u, dvdy[i] = y.v - c.v;
            if (m.mapping == TextureMapping::Cylindrical ||
                m.mapping == TextureMapping::Spherical) {
                dudx[i] = shading::seamDerivative(dudx[i]);
                dudy[i] = shading::seamDerivative(dudy[i]);
            }
        }
    }

    out.hit = laneMask(hit);
    out.object = IntL([&](auto i) { return hit[i] ? hits.object[i] : -1; });
    out.position = lanes(p);
    out.normal = lanes(n);
    out.geometric = lanes(ng);
    out.front = laneMask(front);
    out.entering = laneMask(entering);
    out.distance = lanes(dist);
    out.t = simd::select(out.hit, hits.t, FloatL(0.0f));
    out.dPdx = lanes(dPx);
    out.dPdy = lanes(dPy);
    out.surface = {
        out.position, out.normal, {-rays.direction.x, -rays.direction.y, -rays.direction.z},
        lanes(mA),    lanes(mD),  lanes(mS),
        lanes(mE),    lanes(h)};
    out.surface.view = pipelines::normalizeL(out.surface.view);
    out.reflectivity = lanes(refl);
    out.ior = lanes(ior);
    out.vertexFog = lanes(fog);
    FloatL opacity = lanes(opac);

    // The maps, one material at a time (a packet's lanes share few materials).
    const FloatL one(1.0f);
    pipelines::MapFactors maps;
    bool textured = false;
    bool done[L] = {};
    const FloatL fu = lanes(u), fv = lanes(v), fdudx = lanes(dudx), fdvdx = lanes(dvdx),
                 fdudy = lanes(dudy), fdvdy = lanes(dvdy);
    for (int i = 0; i < L; ++i) {
        if (done[i] || material[i] < 0) continue;
        const Material& m = scene.materials[size_t(material[i])];
        bool same[L];
        for (int j = 0; j < L; ++j) {
            same[j] = material[j] == material[i];
            if (same[j]) done[j] = true;
        }
        if (!pipelines::hasMaps(m)) continue;
        textured = true;
        const MaskL mask = laneMask(same);
        const auto sample = [&](const TextureSlot& slot) {
            return shading::sampleSlot((*ctx_.textures.textures)[size_t(slot.texture)], slot,
                                       ctx_.textures.filter, fu, fv, fdudx, fdvdx, fdudy, fdvdy);
        };
        if (m.diffuseMap.present()) {
            const shading::RgbaT<FloatL> t = sample(m.diffuseMap);
            maps.diffuse = pipelines::select(mask, Vec3L{t.r, t.g, t.b}, maps.diffuse);
            maps.alpha = simd::select(mask, t.a, maps.alpha);
        }
        if (m.specularMap.present()) {
            const shading::RgbaT<FloatL> t = sample(m.specularMap);
            maps.specular = pipelines::select(mask, Vec3L{t.r, t.g, t.b}, maps.specular);
        }
        if (m.emissionMap.present()) {
            const shading::RgbaT<FloatL> t = sample(m.emissionMap);
            maps.emission = pipelines::select(mask, Vec3L{t.r, t.g, t.b}, maps.emission);
        }
    }
    Vec3L colour = lanes(lit);
    if (textured) {
        shading::SurfaceT<FloatL>& s = out.surface;
        s.ambient = s.ambient * maps.diffuse;
        s.diffuse = s.diffuse * maps.diffuse;
        s.specular = s.specular * maps.specular;
        s.emission = s.emission * maps.emission;
        opacity = opacity * maps.alpha;
        if (mode != ShadingMode::Phong) {
            // Textured Gouraud/flat: (A + D)⊗T_d + S⊗T_s + mE⊗T_e (lit_program.h); untextured
            // lanes have S = 0 and T = 1, so the sum is their colour.
            Vec3L withMaps = colour * maps.diffuse + lanes(litSpec) * maps.specular;
            if (ctx_.terms.emission) withMaps = withMaps + s.emission;
            bool mapped[L];
            for (int i = 0; i < L; ++i)
                mapped[i] =
                    material[i] >= 0 && pipelines::hasMaps(scene.materials[size_t(material[i])]);
            colour = pipelines::select(laneMask(mapped), withMaps, colour);
        }
    }
    out.vertexColour = colour;
    out.transmission = simd::clamp01(one - opacity);
    return out;
}

Vec3L TraceScene::localColour(const SurfaceHits& s,
                              std::span<const shading::PreparedLight> lights) const {
    if (settings_.shading != ShadingMode::Phong) return s.vertexColour;
    const shadows::PackShadow shadow{&shadows_, lights, &s.position, &s.geometric, s.hit};
    return ctx_.selected(shading::shade(s.surface, ctx_.sceneAmbient, lights, ctx_.specular, s.hit,
                                        shading::LightLoop::Interleaved4, shadow));
}

FloatL TraceScene::fogFactor(const SurfaceHits& s, bool fromCamera) const {
    if (!ctx_.fogged()) return FloatL(1.0f);
    if (!fromCamera) return shading::fogFactor(ctx_.fog, s.distance);
    if (settings_.shading == ShadingMode::Gouraud && settings_.vertexFog) return s.vertexFog;
    return ctx_.fogFactor(s.position);
}

}  // namespace lucerna::global
