#include "global/trace_scene.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>

#include "core/timer.h"
#include "pipelines/material_maps.h"
#include "pipelines/vertex_lighting.h"
#include "shading/texture_mapping.h"

namespace lucerna::global {

namespace {

MaskL laneMask(const bool* b) {
    return FloatL([&](auto i) { return b[i] ? 1.0f : 0.0f; }) > FloatL(0.0f);
}

}  // namespace

namespace {
// Shadow rays pass through transmissive surfaces in Whitted's and distributed ray tracing.
bool transparentOccludes(const RenderSettings& settings) {
    return settings.method == RenderMethod::Path;
}
}  // namespace

uint64_t TraceScene::geometryKey(const Scene& scene, const RenderSettings& settings) {
    uint64_t h = 1469598103934665603ull;
    const auto mix = [&](uint64_t v) { h = (h ^ v) * 1099511628211ull; };
    mix(transparentOccludes(settings));
    mix(scene.objects.size());
    std::vector<uint64_t> meshes(scene.meshes.size(), 0);
    for (const Object& o : scene.objects) {
        if (o.mesh >= 0 && size_t(o.mesh) < meshes.size()) {
            uint64_t& f = meshes[size_t(o.mesh)];
            if (f == 0) f = scene.meshes[size_t(o.mesh)].fingerprint() | 1u;
            mix(f);
        }
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) mix(std::bit_cast<uint32_t>(o.worldFromObject(r, c)));
        mix(o.material >= 0 && size_t(o.material) < scene.materials.size() &&
            scene.materials[size_t(o.material)].transparent());
    }
    return h;
}

TraceScene::TraceScene(const Scene& scene, const RenderSettings& settings, const Camera& camera,
                       const std::vector<shading::MipTexture>& textures, const ThreadPool& pool,
                       std::shared_ptr<const raytrace::EmbreeScene> bvh)
    : scene_(&scene), settings_(settings), camera_(camera) {
    Timer timer;
    const float aspect = float(settings.width) / float(settings.height);
    // Every object's world vertices (no culling: secondary rays see what the camera does not).
    vertexStage_.run(pool, {scene, camera, camera.clipFromWorld(aspect), true, false, false});
    // Whitted and distributed ray tracing let shadow rays through transmissive surfaces (they
    // do not follow light through glass); the path tracer's glass blocks them, and its
    // caustics come from the paths that find the light through it.
    shadows_.build(scene, settings.shadowOptions, pool, transparentOccludes(settings),
                   std::move(bvh));
    lights_ = shading::prepareLights(scene.lights, settings.shadowOptions.areaSamples);
    ctx_ = pipelines::shadingContext(scene, settings, camera, lights_, textures);
    ctx_.shadows = &shadows_;
    ctx_.frameWidth = ctx_.frameHeight = 0;  // no screen-space technique: lanes pass −1
    std::vector<size_t> all(scene.objects.size());
    std::iota(all.begin(), all.end(), size_t(0));
    pipelines::lightVertices(pool, scene, settings, ctx_, all, vertexStage_.vertices);
    buildMs_ = timer.elapsedMs();
}

SurfaceHits TraceScene::surfaceAt(const RayL& rays, const HitL& hits, const MaskL& active,
                                  const RayDifferentialsL* diff) const {
    constexpr int L = simd::kLanes;
    const Scene& scene = *scene_;
    const ShadingMode mode = settings_.shading;
    SurfaceHits out;

    // Gather, lane by lane: the triangle's world vertices and normals, the material. Missed
    // lanes get a unit triangle and the default material (finite values, masked out later).
    alignas(64) float P[3][3][L], Nv[3][3][L];
    alignas(64) float mA[3][L], mD[3][L], mS[3][L], mE[3][L], h[L], refl[L], opac[L], ior[L];
    int material[L];
    const uint32_t* tri[L];
    const raster::ObjectVertices* ov[L];
    const uint32_t activeBits = simd::bitsFromMask(active);
    uint32_t hitBits = 0;
    for (int i = 0; i < L; ++i) {
        const bool hit = ((activeBits >> i) & 1u) && hits.object[i] >= 0;
        material[i] = -1;
        tri[i] = nullptr;
        ov[i] = nullptr;
        if (!hit) {
            for (int k = 0; k < 3; ++k)
                for (int c = 0; c < 3; ++c) P[k][c][i] = float(k == c + 1), Nv[k][c][i] = 0;
            for (int c = 0; c < 3; ++c) mA[c][i] = mD[c][i] = mS[c][i] = mE[c][i] = 0;
            h[i] = 0, refl[i] = 0, opac[i] = 1, ior[i] = 1;
            continue;
        }
        hitBits |= 1u << i;
        const Object& object = scene.objects[size_t(hits.object[i])];
        const Mesh& mesh = scene.meshes[size_t(object.mesh)];
        ov[i] = &vertexStage_.vertices[size_t(hits.object[i])];
        tri[i] = mesh.indices.data() + 3 * size_t(hits.triangle[i]);
        for (int k = 0; k < 3; ++k) {
            const Vec3f& q = ov[i]->positions[tri[i][k]];
            const Vec3f& n = ov[i]->normals[tri[i][k]];
            for (int c = 0; c < 3; ++c) P[k][c][i] = q[c], Nv[k][c][i] = n[c];
        }
        const Material& m = scene.materials[size_t(object.material)];
        material[i] = object.material;
        for (int c = 0; c < 3; ++c)
            mA[c][i] = m.ambient[c], mD[c][i] = m.diffuse[c], mS[c][i] = m.specular[c],
            mE[c][i] = m.emission[c];
        h[i] = m.shininess, refl[i] = m.reflectivity, opac[i] = m.opacity, ior[i] = m.ior;
    }
    const auto vec = [](const float(&a)[3][L]) {
        return Vec3L{simd::load<FloatL>(a[0]), simd::load<FloatL>(a[1]), simd::load<FloatL>(a[2])};
    };

    // The geometry, 16 lanes at once.
    out.hit = simd::maskFromBits(hitBits);
    const FloatL zero(0.0f), one(1.0f);
    const FloatL b1 = simd::select(out.hit, hits.u, zero), b2 = simd::select(out.hit, hits.v, zero);
    const FloatL b0 = one - b1 - b2;
    const Vec3L P0 = vec(P[0]), P1 = vec(P[1]), P2 = vec(P[2]);
    const Vec3L& D = rays.direction;
    const Vec3L e1 = P1 - P0, e2 = P2 - P0;
    const Vec3L N{e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x};
    const FloatL n2 = dot(N, N);
    const MaskL proper = n2 > zero;
    const FloatL invN = simd::select(proper, one / simd::sqrt(n2), zero);
    Vec3L face = N * invN;
    face.z = simd::select(proper, face.z, one);
    out.position = P0 * b0 + P1 * b1 + P2 * b2;
    out.front = dot(face, D) < zero;
    const Vec3L vsum = vec(Nv[0]) * b0 + vec(Nv[1]) * b1 + vec(Nv[2]) * b2;
    const MaskL hasNormal = dot(vsum, vsum) > zero;
    const Vec3L vn = pipelines::select(hasNormal, pipelines::normalizeL(vsum), face);
    out.entering = dot(vn, D) < zero;
    const Vec3L backFace{-face.x, -face.y, -face.z}, backVn{-vn.x, -vn.y, -vn.z};
    out.geometric = pipelines::select(out.front, face, backFace);
    out.normal =
        mode == ShadingMode::Flat ? out.geometric : pipelines::select(out.front, vn, backVn);
    out.t = simd::select(out.hit, hits.t, zero);
    out.distance = out.t * simd::sqrt(dot(D, D));
    out.object = simd::select(simd::toIntMask(out.hit), hits.object, IntL(-1));

    // The ray differentials transferred to the triangle's plane, and as barycentric
    // derivatives (texture coordinates and their derivatives).
    FloatL db1x = zero, db2x = zero, db1y = zero, db2y = zero;
    const Vec3L zero3{zero, zero, zero};
    out.dPdx = out.dPdy = zero3;
    if (diff) {
        const FloatL dn = dot(D, N);
        const FloatL invDn = simd::select(dn != zero, one / dn, zero);
        const auto transfer = [&](const Vec3L& dO, const Vec3L& dD) {
            const Vec3L dP = dO + dD * out.t;
            return dP - D * (dot(dP, N) * invDn);
        };
        out.dPdx = transfer(diff->dOdx, diff->dDdx);
        out.dPdy = transfer(diff->dOdy, diff->dDdy);
        const FloatL invN2 = simd::select(proper, one / n2, zero);
        const Vec3L c1{(e2.y * N.z - e2.z * N.y) * invN2, (e2.z * N.x - e2.x * N.z) * invN2,
                       (e2.x * N.y - e2.y * N.x) * invN2};
        const Vec3L c2{(N.y * e1.z - N.z * e1.y) * invN2, (N.z * e1.x - N.x * e1.z) * invN2,
                       (N.x * e1.y - N.y * e1.x) * invN2};
        db1x = dot(out.dPdx, c1), db2x = dot(out.dPdx, c2);
        db1y = dot(out.dPdy, c1), db2y = dot(out.dPdy, c2);
        out.dPdx = pipelines::select(out.hit, out.dPdx, zero3);
        out.dPdy = pipelines::select(out.hit, out.dPdy, zero3);
    }

    // Lane by lane again where the material or the shading needs it: texture coordinates, the
    // lit colours of Gouraud and flat shading, their fog.
    alignas(64) float u[L] = {}, v[L] = {}, dudx[L] = {}, dvdx[L] = {}, dudy[L] = {}, dvdy[L] = {};
    alignas(64) float lit[3][L] = {}, litSpec[3][L] = {}, fog[L];
    const uint32_t frontBits = simd::bitsFromMask(out.front);
    for (int i = 0; i < L; ++i) {
        fog[i] = 1.0f;
        if (!((hitBits >> i) & 1u)) continue;
        const uint32_t* idx = tri[i];
        const float c0 = b0[i], c1 = b1[i], c2 = b2[i];
        if (mode != ShadingMode::Phong) {
            const raster::ObjectVertices::LitSide& side = ov[i]->litSide((frontBits >> i) & 1u);
            const bool split = !side.specular.empty();
            Vec3f c, sp{0, 0, 0};
            if (mode == ShadingMode::Gouraud) {
                c = side.colors[idx[0]] * c0 + side.colors[idx[1]] * c1 + side.colors[idx[2]] * c2;
                if (split)
                    sp = side.specular[idx[0]] * c0 + side.specular[idx[1]] * c1 +
                         side.specular[idx[2]] * c2;
                if (!ov[i]->vertexFog.empty())
                    fog[i] = ov[i]->vertexFog[idx[0]] * c0 + ov[i]->vertexFog[idx[1]] * c1 +
                             ov[i]->vertexFog[idx[2]] * c2;
            } else {
                c = side.colors[size_t(hits.triangle[i])];
                if (split) sp = side.specular[size_t(hits.triangle[i])];
            }
            for (int k = 0; k < 3; ++k) lit[k][i] = c[k], litSpec[k][i] = sp[k];
        }
        const Material& m = scene.materials[size_t(material[i])];
        if (!pipelines::hasMaps(m)) continue;
        const Mesh& mesh = scene.meshes[size_t(scene.objects[size_t(hits.object[i])].mesh)];
        const float x1 = db1x[i], x2 = db2x[i], y1 = db1y[i], y2 = db2y[i];
        if (m.mapping == TextureMapping::Uv) {
            if (mesh.uvs.size() != mesh.positions.size()) {
                material[i] = -1;  // no texture space: the maps are ignored (factor 1)
                continue;
            }
            const Vec2f a = mesh.uvs[idx[0]], b = mesh.uvs[idx[1]], c = mesh.uvs[idx[2]];
            u[i] = a.x * c0 + b.x * c1 + c.x * c2;
            v[i] = a.y * c0 + b.y * c1 + c.y * c2;
            dudx[i] = (b.x - a.x) * x1 + (c.x - a.x) * x2;
            dvdx[i] = (b.y - a.y) * x1 + (c.y - a.y) * x2;
            dudy[i] = (b.x - a.x) * y1 + (c.x - a.x) * y2;
            dvdy[i] = (b.y - a.y) * y1 + (c.y - a.y) * y2;
        } else {
            const Vec3f q0 = mesh.positions[idx[0]], q1 = mesh.positions[idx[1]],
                        q2 = mesh.positions[idx[2]];
            Vec3f on{0, 0, 0};
            if (mesh.normals.size() == mesh.positions.size())
                on = mesh.normals[idx[0]] * c0 + mesh.normals[idx[1]] * c1 +
                     mesh.normals[idx[2]] * c2;
            const auto at = [&](float s1, float s2) {
                const Vec3f q = q0 * (1.0f - s1 - s2) + q1 * s1 + q2 * s2;
                return shading::mapUv(m.mapping, shading::broadcast<float>(q),
                                      shading::broadcast<float>(on), ov[i]->objectBounds);
            };
            const shading::UvT<float> c = at(c1, c2), x = at(c1 + x1, c2 + x2),
                                      y = at(c1 + y1, c2 + y2);
            u[i] = c.u, v[i] = c.v;
            dudx[i] = x.u - c.u, dvdx[i] = x.v - c.v, dudy[i] = y.u - c.u, dvdy[i] = y.v - c.v;
            if (m.mapping == TextureMapping::Cylindrical ||
                m.mapping == TextureMapping::Spherical) {
                dudx[i] = shading::seamDerivative(dudx[i]);
                dudy[i] = shading::seamDerivative(dudy[i]);
            }
        }
    }

    out.surface = {out.position,
                   out.normal,
                   pipelines::normalizeL(Vec3L{-D.x, -D.y, -D.z}),
                   vec(mA),
                   vec(mD),
                   vec(mS),
                   vec(mE),
                   simd::load<FloatL>(h)};
    out.reflectivity = simd::load<FloatL>(refl);
    out.ior = simd::load<FloatL>(ior);
    out.vertexFog = simd::load<FloatL>(fog);
    FloatL opacity = simd::load<FloatL>(opac);

    // The maps, one material at a time (a packet's lanes share few materials).
    pipelines::MapFactors maps;
    bool textured = false;
    bool done[L] = {};
    const FloatL fu = simd::load<FloatL>(u), fv = simd::load<FloatL>(v),
                 fdudx = simd::load<FloatL>(dudx), fdvdx = simd::load<FloatL>(dvdx),
                 fdudy = simd::load<FloatL>(dudy), fdvdy = simd::load<FloatL>(dvdy);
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
    Vec3L colour = vec(lit);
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
            Vec3L withMaps = colour * maps.diffuse + vec(litSpec) * maps.specular;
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

namespace {
// PackShadow that counts the rays it has traced (one per active lane of each shadowed light).
struct CountedShadow {
    const shadows::PackShadow& shadow;
    int64_t* rays;
    FloatL operator()(int k) const {
        if (shadow.provider->casts(shadow.lights[size_t(k)].source))
            *rays += simd::popcount(shadow.active);
        return shadow(k);
    }
};
}  // namespace

Vec3L TraceScene::localColour(const SurfaceHits& s, std::span<const shading::PreparedLight> lights,
                              int64_t& shadowRays) const {
    if (settings_.shading != ShadingMode::Phong) return s.vertexColour;
    const shadows::PackShadow shadow{&shadows_, lights, &s.position, &s.geometric, s.hit};
    return ctx_.selected(shading::shade(s.surface, ctx_.sceneAmbient, lights, ctx_.specular, s.hit,
                                        shading::LightLoop::Interleaved4,
                                        CountedShadow{shadow, &shadowRays}));
}

FloatL TraceScene::fogFactor(const SurfaceHits& s, bool fromCamera) const {
    if (!ctx_.fogged()) return FloatL(1.0f);
    if (!fromCamera) return shading::fogFactor(ctx_.fog, s.distance);
    if (settings_.shading == ShadingMode::Gouraud && settings_.vertexFog) return s.vertexFog;
    return ctx_.fogFactor(s.position);
}

}  // namespace lucerna::global
