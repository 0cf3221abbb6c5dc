// What the ray-traced methods see of a frame, built once per frame: the Embree BVH of every
// object, the world-space vertices of every object (not only those in the camera's view:
// reflected rays see behind the camera), the prepared lights, the shading context the raster
// pipelines use (fog, textures, specular model, the ray-traced shadow provider), and for
// Gouraud and flat shading the lit vertex and face colours — the same arrays the raster path
// interpolates. It turns a packet of 16 hits into the surface points of the illumination model
// (surfaceAt) and evaluates the lecture's local model there (localColour) with the function
// the rasterizer calls (shading::shade through pipelines::LitProgram's conventions), so that a
// ray-traced image without mirrors or glass is the raster image with `--shadows raytraced`.
//
// Conventions at a hit:
//   ng        the triangle's world-space face normal (cross of its world edges), unit;
//   front     the ray arrives on ng's side (the raster path's front face);
//   normal    the interpolated, renormalised vertex normal, flipped on back faces (as the raster
//             path shades a double-sided back face); Flat shading: ng on the front side;
//   entering  the ray arrives on the side the unflipped interpolated normal points to — the
//             side of the medium outside a closed refracting object (so the mesh's normals,
//             not the winding, decide whether a ray enters or leaves glass).
// Shadow rays: every object but those with opacity < 1 occludes in Whitted's and distributed
// ray tracing (their light is not followed through glass: no caustics, and a fully transparent
// object leaves the image as it is); every object in the path tracer.
// Texture coordinates come with their screen derivatives from ray differentials (Igehy,
// "Tracing Ray Differentials", SIGGRAPH 1999): each ray carries ∂origin/∂x, ∂origin/∂y,
// ∂direction/∂x, ∂direction/∂y; at the hit the offsets are transferred to the triangle's plane
// and turned into barycentric, then texture-coordinate, derivatives, which select the mip level
// as the 2×2 quads' differences do in the rasterizer.
// Cost: one BVH build (the scene's triangles; ~0.16 s for the atrium on one thread), the vertex
// stage of every object, Gouraud/flat: one evaluation per vertex or face.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "core/parallel.h"
#include "pipelines/lit_program.h"
#include "raster/vertex_stage.h"
#include "raytrace/embree_scene.h"
#include "scene/render_settings.h"
#include "scene/scene.h"
#include "shading/illumination.h"
#include "shadows/raytraced.h"

namespace lucerna::global {

using raytrace::HitL;
using raytrace::RayL;
using simd::FloatL;
using simd::IntL;
using simd::MaskL;
using Vec3L = shading::Vec3T<FloatL>;

// The rays' differentials with respect to the image's x and y (pixels).
struct RayDifferentialsL {
    Vec3L dOdx, dOdy, dDdx, dDdy;
};

// A packet of 16 hits as surface points.
struct SurfaceHits {
    MaskL hit;         // lanes whose ray hit a triangle
    IntL object{-1};   // Scene::objects index, −1 where missed
    Vec3L position;    // world, rebuilt from the barycentrics on the world triangle
    Vec3L normal;      // shading normal (see the file's conventions)
    Vec3L geometric;   // unit face normal, on the ray's side
    MaskL front;       // the ray arrives on the face normal's side
    MaskL entering;    // the ray arrives on the side the vertex normals point to
    FloatL distance;   // |hit − origin|
    FloatL t;          // the ray's t at the hit
    Vec3L dPdx, dPdy;  // the hit point's differentials on the triangle's plane (0 without)
    // The material, with its maps (factors at the hit's texture coordinates), per lane.
    shading::SurfaceT<FloatL> surface;       // view = −direction (unit)
    FloatL reflectivity, transmission, ior;  // transmission = 1 − opacity × map alpha
    // Gouraud and flat shading: the lit colour the raster path would interpolate, with the maps
    // applied (pipelines/lit_program.h), per lane.
    Vec3L vertexColour;
    FloatL vertexFog{1.0f};  // Gouraud with per-vertex fog: the interpolated factor
};

// The tracers' queues hold one record per ray; a packet is 16 of them. Lane i holds record i's
// Vec3f `member` (lanes from n on: (0, 0, 1), finite and never active).
template <class Record>
Vec3L gatherLanes(const Record* records, int n, Vec3f Record::*member) {
    return {FloatL([&](auto i) { return int(i) < n ? (records[int(i)].*member).x : 0.0f; }),
            FloatL([&](auto i) { return int(i) < n ? (records[int(i)].*member).y : 0.0f; }),
            FloatL([&](auto i) { return int(i) < n ? (records[int(i)].*member).z : 1.0f; })};
}
// The rays of n ≤ 16 records with `origin` and `direction` members, for t in [tnear, tfar];
// `active`: the lanes below n.
template <class Record>
RayL queuedRays(const Record* records, int n, float tnear, float tfar, MaskL& active) {
    active = FloatL([](auto i) { return float(i); }) < FloatL(float(n));
    RayL ray;
    ray.origin = gatherLanes(records, n, &Record::origin);
    ray.direction = gatherLanes(records, n, &Record::direction);
    ray.tnear = FloatL(tnear);
    ray.tfar = FloatL(tfar);
    return ray;
}

class TraceScene {
public:
    // Builds everything for `scene` under `settings` (its shading mode, specular model, fog
    // override, texture filter, area samples) from `camera`. textures: the scene's with their
    // mip chains (the renderer keeps them). bvh: one built by an earlier TraceScene over the
    // same geometry (geometryKey), used instead of building one. Throws lucerna::Error for bad
    // lights or meshes.
    TraceScene(const Scene& scene, const RenderSettings& settings, const Camera& camera,
               const std::vector<shading::MipTexture>& textures, const ThreadPool& pool,
               std::shared_ptr<const raytrace::EmbreeScene> bvh = nullptr);

    // What the BVH depends on, hashed: every object's mesh (its fingerprint), transform and
    // whether its material lets shadow rays through under `settings`' method. O(the scene's
    // size): about a millisecond per 10⁵ triangles.
    static uint64_t geometryKey(const Scene& scene, const RenderSettings& settings);
    const std::shared_ptr<const raytrace::EmbreeScene>& bvh() const { return shadows_.shared(); }

    const Scene& scene() const { return *scene_; }
    const RenderSettings& settings() const { return settings_; }
    const Camera& camera() const { return camera_; }
    const raytrace::EmbreeScene& embree() const { return *shadows_.scene(); }
    std::span<const shading::PreparedLight> lights() const { return lights_; }
    const pipelines::ShadingContext& context() const { return ctx_; }
    const std::vector<raster::ObjectVertices>& vertices() const { return vertexStage_.vertices; }
    double buildMs() const { return buildMs_; }
    size_t memoryBytes() const { return shadows_.memoryBytes(); }

    // The surface points of the hits of `rays` (lanes outside `active` or missed: hit false).
    // `diff` null: no differentials (textures at the finest level the filter allows).
    SurfaceHits surfaceAt(const RayL& rays, const HitL& hits, const MaskL& active,
                          const RayDifferentialsL* diff) const;

    // The lecture's local model at the hits, I = mE + sA⊗mA + Σ shadow·(...), with ray-traced
    // shadows for every prepared light that casts them (area lights by their fixed samples),
    // at the settings' shading frequency. `lights` defaults to the frame's prepared lights
    // (distributed ray tracing passes those without the area lights' samples).
    // Adds the shadow rays it traces to `shadowRays`.
    Vec3L localColour(const SurfaceHits& s, std::span<const shading::PreparedLight> lights,
                      int64_t& shadowRays) const;
    Vec3L localColour(const SurfaceHits& s, int64_t& shadowRays) const {
        return localColour(s, lights_, shadowRays);
    }

    // Whether fog applies (the shaded view of a scene with fog).
    bool fogged() const { return ctx_.fogged(); }
    // The fog factor f of the segment that reached the hits (1: no fog): from the camera, the
    // raster path's (eye-plane or radial distance, Gouraud's per-vertex factor); after a bounce,
    // the segment's length as the radial distance. The caller blends f·L + (1 − f)·fog colour.
    FloatL fogFactor(const SurfaceHits& s, bool fromCamera) const;

private:
    const Scene* scene_;
    RenderSettings settings_;
    Camera camera_;
    raster::VertexStage vertexStage_;
    shadows::RayTracedShadows shadows_;
    std::vector<shading::PreparedLight> lights_;
    pipelines::ShadingContext ctx_;
    double buildMs_ = 0;
};

}  // namespace lucerna::global
