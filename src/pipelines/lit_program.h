// The shaded view's fragment program: the illumination model (src/shading) at the chosen
// shading frequency, with the material's texture maps.
//   Phong    per pixel: world position and normal interpolated (perspective-correct), the
//            normal renormalised, the maps sampled, the equation evaluated for every fragment.
//   Gouraud  per vertex: the vertex stage lit every vertex (litVertices); fragments
//            interpolate the colours.
//   Flat     per triangle: the vertex stage lit each triangle once at its centroid with its
//            geometric normal (litFaces); fragments take that colour.
// Textures with Gouraud and flat shading: a map cannot enter a per-vertex evaluation, so the
// vertex stage keeps what each map multiplies apart (ambient + diffuse, specular; ObjectVertices)
// and the fragment combines c = (A + D)⊗T_d + S⊗T_s + mE⊗T_e: exact, because the equation is
// linear in mA, mD, mS and mE (OpenGL's separate specular colour does the same for one map).
// Fog (c = f·c + (1 − f)·cf) is evaluated per pixel, or per vertex and interpolated with
// Gouraud shading. Alpha is the material's opacity times the diffuse map's alpha, for the
// blended transparent pass.
// The term views (ambient, diffuse, specular, emission) show one sum of the equation at the same
// frequency, with the maps and without fog; albedo shows mD ⊗ diffuse map, unlit.
#pragma once

#include <algorithm>
#include <span>

#include "pipelines/material_maps.h"
#include "pipelines/scene_view.h"
#include "scene/render_settings.h"
#include "shading/fog.h"
#include "shadows/shadow_provider.h"

namespace lucerna::pipelines {

// Which sums of the equation a colour view shows.
struct TermSelection {
    bool ambient = true, diffuse = true, specular = true, emission = true;
};
inline TermSelection termsOf(DebugView view) {
    switch (view) {
        case DebugView::Ambient:
            return {true, false, false, false};
        case DebugView::Diffuse:
            return {false, true, false, false};
        case DebugView::Specular:
            return {false, false, true, false};
        case DebugView::Emission:
            return {false, false, false, true};
        default:
            return {};
    }
}

struct ShadingContext {
    std::span<const shading::PreparedLight> lights;
    shading::SpecularModel specular = shading::SpecularModel::Blinn;
    Color3f sceneAmbient{0.0f};
    Vec3f eye{0, 0, 0};
    bool orthographic = false;
    Vec3f towardsViewer{0, 0, 1};  // orthographic: −(view direction)
    Fog fog;                       // the scene's, with the settings' distance override
    bool vertexFog = true;         // Gouraud: fog per vertex (false: per fragment, OpenGL preset)
    bool clampBeforeFog = false;   // saturate the lit colour before fog blends it (OpenGL)
    Mat4f viewFromWorld;
    DebugView view = DebugView::Shaded;  // Shaded, a term view or Albedo
    TermSelection terms;                 // termsOf(view)
    TextureContext textures;
    // The frame's shadow technique (src/shadows/shadow_provider.h); null: unshadowed, and the
    // kernel runs without a shadow callback.
    const shadows::ShadowProvider* shadows = nullptr;
    // The frame's size in pixels: shadow lookups pass each lane's pixel index (the screen-space
    // techniques answer by pixel); 0: unknown, lanes pass −1.
    int frameWidth = 0, frameHeight = 0;

    bool fogged() const { return view == DebugView::Shaded && fog.mode != Fog::Mode::None; }
    // Fog factor of world-space points (1: no fog).
    template <class F>
    F fogFactor(const shading::Vec3T<F>& p) const {
        const Mat4f& m = viewFromWorld;
        F vx = p.x * m(0, 0) + p.y * m(0, 1) + p.z * m(0, 2) + m(0, 3);
        F vy = p.x * m(1, 0) + p.y * m(1, 1) + p.z * m(1, 2) + m(1, 3);
        F vz = p.x * m(2, 0) + p.y * m(2, 1) + p.z * m(2, 2) + m(2, 3);
        return shading::fogFactor(fog, shading::fogDistance(fog, vx, vy, vz));
    }
    // Colours c blended with the fog by factor f: saturated first under clampBeforeFog (what
    // OpenGL computes: the colour sum is clamped before fog, GL 2.1 §2.14.6 and §3.10),
    // otherwise the HDR colour, which the tone curve maps afterwards.
    template <class F>
    shading::Vec3T<F> withFog(const F& f, shading::Vec3T<F> c) const {
        if (clampBeforeFog) c = {simd::clamp01(c.x), simd::clamp01(c.y), simd::clamp01(c.z)};
        return shading::applyFog(f, c, shading::broadcast<F>(fog.color));
    }
    // The selected sums of the equation.
    template <class F>
    shading::Vec3T<F> selected(const shading::ShadeTerms<F>& t) const {
        shading::Vec3T<F> c{F(0.0f), F(0.0f), F(0.0f)};
        if (terms.ambient) c = c + t.ambient;
        if (terms.diffuse) c = c + t.diffuse;
        if (terms.specular) c = c + t.specular;
        if (terms.emission) c = c + t.emission;
        return c;
    }
};

// What the illumination model needs this frame (the shadow provider is set once the shadows
// are built).
inline ShadingContext shadingContext(const Scene& scene, const RenderSettings& settings,
                                     const Camera& camera,
                                     std::span<const shading::PreparedLight> lights,
                                     const std::vector<shading::MipTexture>& textures) {
    ShadingContext ctx;
    ctx.lights = lights;
    ctx.specular = settings.specular;
    ctx.sceneAmbient = scene.ambient;
    ctx.eye = camera.eye;
    ctx.orthographic = camera.projection == Camera::Projection::Orthographic;
    ctx.towardsViewer = normalize(camera.eye - camera.target);
    ctx.fog = settings.fog.appliedTo(scene.fog);
    ctx.vertexFog = settings.vertexFog;
    ctx.clampBeforeFog = settings.clampBeforeFog;
    ctx.viewFromWorld = camera.viewFromWorld();
    ctx.view = settings.view;
    ctx.terms = termsOf(settings.view);
    ctx.textures = {&textures, settings.textureFilter};
    ctx.frameWidth = settings.width;
    ctx.frameHeight = settings.height;
    return ctx;
}

// A surface point per lane with the object's material, for the kernel.
inline shading::SurfaceT<FloatL> surface(const Material& m, const Vec3L& p, const Vec3L& n,
                                         const ShadingContext& ctx) {
    Vec3L v = ctx.orthographic ? shading::broadcast<FloatL>(ctx.towardsViewer)
                               : normalizeL(shading::broadcast<FloatL>(ctx.eye) - p);
    return {p,
            n,
            v,
            shading::broadcast<FloatL>(m.ambient),
            shading::broadcast<FloatL>(m.diffuse),
            shading::broadcast<FloatL>(m.specular),
            shading::broadcast<FloatL>(m.emission),
            FloatL(m.shininess)};
}

// Light selectors: which lights a pack of fragments evaluates (the only thing pipelines vary in
// the shading). forEach(f, fn) calls fn(lights, mask) with masks that partition f.active; every
// lane sees each light that can reach it in the order of ShadingContext::lights, so the sums
// (and the image) do not depend on the selector.
struct AllLights {
    std::span<const shading::PreparedLight> lights;
    template <class Fn>
    void forEach(const Fragments& f, Fn&& fn) const {
        fn(lights, f.active);
    }
};

template <ShadingMode kMode, class Lights = AllLights>
struct LitProgram {
    static constexpr bool kShades = true;
    // Per-pixel shading runs the illumination kernel: its passes run under FTZ/DAZ
    // (simd::FlushDenormals, taken by the rasterizer on every worker; DESIGN §8).
    static constexpr bool kFlushDenormals = kMode == ShadingMode::Phong;
    SceneView view;
    const ShadingContext* ctx;
    const Lights* lights;  // per-pixel shading only; Gouraud and flat were lit per vertex

    // Packed calls (several triangles of a draw in one pack): per-pixel shading without
    // texture maps, which need the quads' derivatives.
    bool packs(uint32_t drawId) const {
        return kMode == ShadingMode::Phong && !hasMaps(view.material(drawId));
    }

    // Packed shading, a block ahead: the attributes shade() interpolates for triangle t (only
    // where the frame has them: the albedo view makes no world-space vertices).
    void prefetch(const raster::TriangleSetup& t) const {
        if constexpr (kMode == ShadingMode::Phong) {
            const ObjectVertices& data = (*view.vertices)[t.drawId];
            const size_t n = std::min(data.positions.size(), data.normals.size());
            for (const uint32_t v : t.vertices)
                if (v < n) {
                    simd::prefetch(data.positions.data() + v);
                    simd::prefetch(data.normals.data() + v);
                }
        }
    }

    // Whether the selector lists some light for some lane of f.
    bool reached(const Fragments& f) const {
        bool any = false;
        lights->forEach(f, [&](std::span<const shading::PreparedLight> group, const simd::MaskL&) {
            any = any || !group.empty();
        });
        return any;
    }
    // Packed shading: shade() reads no attribute of the lanes where it shows the albedo of a
    // material without maps, or takes the unlit path without fog for want of listed lights
    // (a third of the packs at 1024 small lights on the atrium, nearly all with one light).
    bool needsBarycentrics(const Fragments& f) const {
        if (kMode != ShadingMode::Phong || hasMaps(view.material(f))) return true;
        if (ctx->view == DebugView::Albedo) return false;
        return ctx->fogged() || reached(f);
    }
    // Whether `light` can reach one of the lanes `mask` at the points p: the kernel's range test
    // d² < range² (with a relative margin far above its rounding, so that "no" is certain).
    // Where it cannot, the kernel sums exactly 0 for the light.
    static bool canReach(const shading::PreparedLight& light, const Vec3L& p,
                         const simd::MaskL& mask) {
        const Vec3L L = shading::broadcast<FloatL>(light.position) - p * FloatL(light.w);
        const FloatL d2 = L.x * L.x + L.y * L.y + L.z * L.z;
        return simd::any(mask && d2 < FloatL(light.range2 * (1.0f + 1e-5f)));
    }
    // Whether some light of the selector's lists can reach some lane of f at the points p,
    // stopping at the first that can. Where none can, the unlit path gives the kernel's bits for
    // much less: with small ranges ~40% of the packs of tiles with lights (1024 small lights on
    // the atrium). Lists longer than kPretestLights (forward's per-object lists) go to the
    // kernel, whose early-outs do the same test.
    static constexpr size_t kPretestLights = 32;
    [[gnu::noinline]] LUCERNA_FLATTEN bool reaches(const Fragments& f, const Vec3L& p) const {
        bool any = false;
        lights->forEach(
            f, [&](std::span<const shading::PreparedLight> group, const simd::MaskL& mask) {
                if (any || group.empty()) return;
                if (group.size() > kPretestLights) {
                    any = true;
                    return;
                }
                for (const shading::PreparedLight& light : group)
                    if (canReach(light, p, mask)) {
                        any = true;
                        return;
                    }
            });
        return any;
    }
    // The lights of `group` that can reach one of the lanes `mask` at p, in their order, copied
    // to `out` (a list longer than kPretestLights is returned as it is). The kernel then forms
    // its groups of four from lights that count: with a tile's whole list, a group was computed
    // whenever one of its four reached a lane. The sums are the same (a light left out would
    // have added exactly 0 to each).
    static std::span<const shading::PreparedLight> reaching(
        std::span<const shading::PreparedLight> group, const Vec3L& p, const simd::MaskL& mask,
        shading::PreparedLight (&out)[kPretestLights]) {
        if (group.size() > kPretestLights) return group;
        size_t n = 0;
        for (const shading::PreparedLight& light : group)
            if (canReach(light, p, mask)) out[n++] = light;
        return {out, n};
    }

    // The per-pixel path in pieces, each out of line and flattened (LUCERNA_FLATTEN): left to
    // itself, GCC 12 kept many of the fixed_size simd operators in shade() as calls (perf).
    //
    // No light reaches these lanes (a tile or cluster with an empty list, an object no light's
    // range touches, points beyond the range of every listed light): every light sum is 0, so
    // I = mE + sA⊗mA, the bits the kernel gives, without the normal, the view vector or the
    // kernel.
    [[gnu::noinline]] LUCERNA_FLATTEN void unlit(const Fragments& f, const Material& m,
                                                 const MapFactors& maps, bool textured,
                                                 const Vec3L& p, Vec3L& c) const {
        using shading::broadcast;
        const Vec3L zero{FloatL(0.0f), FloatL(0.0f), FloatL(0.0f)};
        Vec3L ambient = broadcast<FloatL>(m.ambient);
        Vec3L emission = broadcast<FloatL>(m.emission);
        if (textured) {
            ambient = ambient * maps.diffuse;
            emission = emission * maps.emission;
        }
        ambient = ambient * broadcast<FloatL>(ctx->sceneAmbient);
        c = zero +
            ctx->selected(shading::ShadeTerms<FloatL>{select(f.active, ambient, zero), zero, zero,
                                                      select(f.active, emission, zero)});
        if (ctx->fogged()) c = ctx->withFog(ctx->fogFactor(p), c);
    }
    // The surface point of each lane at its interpolated position p: the interpolated normal,
    // the material, its maps.
    // (Returned by value, built in place: assigned through a reference, the 1.4 KB went
    // through a memcpy.)
    [[gnu::noinline]] LUCERNA_FLATTEN shading::SurfaceT<FloatL> phongSurface(const Fragments& f,
                                                                             const Material& m,
                                                                             const Vec3L& p,
                                                                             const MapFactors& maps,
                                                                             bool textured) const {
        shading::SurfaceT<FloatL> s = surface(m, p, view.normal(f), *ctx);
        if (textured) {
            s.ambient = s.ambient * maps.diffuse;
            s.diffuse = s.diffuse * maps.diffuse;
            s.specular = s.specular * maps.specular;
            s.emission = s.emission * maps.emission;
        }
        return s;
    }
    // The sums of the selector's lights (each lane is in exactly one group, so its ambient and
    // emission count once).
    [[gnu::noinline]] LUCERNA_FLATTEN void unshadowedSum(const Fragments& f,
                                                         const shading::SurfaceT<FloatL>& s,
                                                         Vec3L& c) const {
        static thread_local shading::PreparedLight kept[kPretestLights];  // constructed once
        lights->forEach(
            f, [&](std::span<const shading::PreparedLight> group, const simd::MaskL& mask) {
                c = c + ctx->selected(shading::shade(s, ctx->sceneAmbient,
                                                     reaching(group, s.position, mask, kept),
                                                     ctx->specular, mask));
            });
    }

    void shade(const Fragments& f, ColorL& out) const {
        using shading::broadcast;
        const Material& m = view.material(f);
        const bool textured = hasMaps(m);
        const MapFactors maps = textured ? sampleMaps(view, f, m, ctx->textures) : MapFactors{};
        const FloatL alpha = FloatL(m.opacity) * maps.alpha;
        if (ctx->view == DebugView::Albedo) {
            const Vec3L c = broadcast<FloatL>(m.diffuse) * maps.diffuse;
            out = {c.x, c.y, c.z, alpha};
            return;
        }
        const ObjectVertices& data = view.data(f);
        Vec3L c;
        FloatL fog(1.0f);
        if constexpr (kMode == ShadingMode::Phong) {
            // Without a listed light the points are needed for fog only (needsBarycentrics).
            const bool listed = reached(f);
            const Vec3L p = listed || ctx->fogged() ? view.attribute(f, data.positions) : Vec3L{};
            if (!listed || !reaches(f, p)) {
                unlit(f, m, maps, textured, p, c);
                out = {c.x, c.y, c.z, alpha};
                return;
            }
            const shading::SurfaceT<FloatL> s = phongSurface(f, m, p, maps, textured);
            c = {FloatL(0.0f), FloatL(0.0f), FloatL(0.0f)};
            if (ctx->shadows) {
                // Shadows need the triangle's geometric normal (normal offsets, slope bias).
                const Vec3L ng = view.faceNormal(f);
                lights->forEach(
                    f, [&](std::span<const shading::PreparedLight> group, const simd::MaskL& mask) {
                        const shadows::PackShadow shadow{
                            ctx->shadows,
                            group,
                            &p,
                            &ng,
                            mask,
                            ctx->frameWidth > 0
                                ? shadows::blockPixels(f.x, f.y, ctx->frameWidth, ctx->frameHeight)
                                : simd::IntL(-1)};
                        c = c + ctx->selected(
                                    shading::shade(s, ctx->sceneAmbient, group, ctx->specular, mask,
                                                   shading::LightLoop::Interleaved4, shadow));
                    });
            } else {
                unshadowedSum(f, s, c);
            }
            if (ctx->fogged()) fog = ctx->fogFactor(p);
        } else {
            // The vertex stage's colours: interpolated (Gouraud) or the triangle's (flat).
            const ObjectVertices::LitSide& side = data.litSide(f.frontFacing);
            const auto fetch = [&](const std::vector<Color3f>& lit) {
                if constexpr (kMode == ShadingMode::Gouraud) return view.attribute(f, lit);
                return broadcast<FloatL>(lit[f.triangle->primitiveId]);
            };
            c = fetch(side.colors);
            if (textured) {
                c = c * maps.diffuse + fetch(side.specular) * maps.specular;
                if (ctx->terms.emission) c = c + broadcast<FloatL>(m.emission) * maps.emission;
            }
            if (ctx->fogged()) {
                // Gouraud: per-vertex fog, interpolated (GL 2.1 §3.10 allows it), unless the
                // settings ask for it per fragment from the interpolated eye distance, as Mesa
                // computes it (RenderSettings::vertexFog); flat: always per fragment.
                if (kMode == ShadingMode::Gouraud && ctx->vertexFog)
                    fog = view.attribute(f, data.vertexFog);
                else
                    fog = ctx->fogFactor(view.attribute(f, data.positions));
            }
        }
        if (ctx->fogged()) c = ctx->withFog(fog, c);
        out = {c.x, c.y, c.z, alpha};
    }
};

}  // namespace lucerna::pipelines
