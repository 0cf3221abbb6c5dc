// The shaded view's fragment program: the illumination model (src/shading) at the chosen
// shading frequency (issue 3 item 3).
//   Phong    per pixel: world position and normal interpolated (perspective-correct), the
//            normal renormalised, the equation evaluated for every fragment.
//   Gouraud  per vertex: the vertex stage lit every vertex (litVertices); fragments
//            interpolate the colours.
//   Flat     per triangle: the vertex stage lit each triangle once at its centroid with its
//            geometric normal (litFaces); fragments take that colour.
// Fog (c = f·c + (1 − f)·cf) is evaluated per pixel, or per vertex and interpolated with
// Gouraud shading. Alpha is the material's opacity, for the blended transparent pass.
#pragma once

#include <span>

#include "render/scene_view.h"
#include "scene/render_settings.h"
#include "shading/fog.h"

namespace lucerna::render {

struct ShadingContext {
    std::span<const shading::PreparedLight> lights;
    shading::SpecularModel specular = shading::SpecularModel::Blinn;
    Color3f sceneAmbient{0.0f};
    Vec3f eye{0, 0, 0};
    bool orthographic = false;
    Vec3f towardsViewer{0, 0, 1};  // orthographic: −(view direction)
    Fog fog;                       // the scene's, with the settings' distance override
    Mat4f viewFromWorld;

    bool fogged() const { return fog.mode != Fog::Mode::None; }
    // Fog factor of world-space points (1: no fog).
    template <class F>
    F fogFactor(const shading::Vec3T<F>& p) const {
        const Mat4f& m = viewFromWorld;
        F vx = p.x * m(0, 0) + p.y * m(0, 1) + p.z * m(0, 2) + m(0, 3);
        F vy = p.x * m(1, 0) + p.y * m(1, 1) + p.z * m(1, 2) + m(1, 3);
        F vz = p.x * m(2, 0) + p.y * m(2, 1) + p.z * m(2, 2) + m(2, 3);
        return shading::fogFactor(fog, shading::fogDistance(fog, vx, vy, vz));
    }
};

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

template <ShadingMode kMode>
struct LitProgram {
    static constexpr bool kShades = true;
    SceneView view;
    const ShadingContext* ctx;

    void shade(const Fragments& f, ColorL& out) const {
        const Material& m = view.material(f);
        Vec3L c;
        FloatL fog(1.0f);
        if constexpr (kMode == ShadingMode::Phong) {
            const Vec3L p = view.attribute(f, view.data(f).positions);
            c = shading::shade(surface(m, p, view.normal(f), *ctx), ctx->sceneAmbient,
                               ctx->lights, ctx->specular, f.active)
                    .total();
            if (ctx->fogged()) fog = ctx->fogFactor(p);
        } else if constexpr (kMode == ShadingMode::Gouraud) {
            // Per-vertex fog, interpolated, as OpenGL computes it with Gouraud shading.
            c = view.attribute(f, view.data(f).vertexColors);
            if (ctx->fogged()) fog = view.attribute(f, view.data(f).vertexFog);
        } else {
            c = shading::broadcast<FloatL>(view.data(f).faceColors[f.triangle->primitiveId]);
            if (ctx->fogged()) fog = ctx->fogFactor(view.attribute(f, view.data(f).positions));
        }
        if (ctx->fogged()) c = shading::applyFog(fog, c, shading::broadcast<FloatL>(ctx->fog.color));
        out = {c.x, c.y, c.z, FloatL(m.opacity)};
    }
};

}  // namespace lucerna::render
