// A material's texture maps at a fragment pack: where the texture coordinates
// come from, their screen derivatives, and the factors the maps contribute. Shared by the pipelines
// in src/pipelines; the sampling itself is src/shading/texture_sampler.h, the mapping functions
// src/shading/texture_mapping.h.
//
// Texture coordinates: Material::mapping = Uv reads the mesh's UVs (interpolated perspective-
// correctly); a mesh without UVs has no texture space, so its maps are ignored (factor 1) rather
// than stretching one texel over it. Planar, cylindrical, spherical and box mapping project the
// OBJECT-space position (and normal, for box) inside the mesh's bounds, so a texture stays
// attached to an object as it moves.
//
// Derivatives: ddx/ddy of the 2×2 quads (raster::ddx, raster::ddy), valid in every lane. Across
// the seam of the angular mappings (u jumps from 1 to 0) a Repeat-wrapped u takes
// seamDerivative, so the seam does not read as extreme minification.
//
// Factors: the diffuse map multiplies mD and mA (MTL and glTF use one base colour for both) and
// its alpha the opacity; the specular map multiplies mS; the emission map mE. Colour maps were
// decoded from sRGB on load, so every factor is linear.
#pragma once

#include <vector>

#include "pipelines/scene_view.h"
#include "scene/render_settings.h"
#include "shading/texture_mapping.h"
#include "shading/texture_sampler.h"

namespace lucerna::pipelines {

// The scene's textures with their mip chains, and the filter of this frame.
struct TextureContext {
    const std::vector<shading::MipTexture>* textures = nullptr;  // one per Scene::textures
    TextureFilter filter = TextureFilter::Trilinear;
};

// The multiplicative factors of one material's maps for a pack of fragments (1 where absent).
struct MapFactors {
    Vec3L diffuse{FloatL(1.0f), FloatL(1.0f), FloatL(1.0f)};
    Vec3L specular{FloatL(1.0f), FloatL(1.0f), FloatL(1.0f)};
    Vec3L emission{FloatL(1.0f), FloatL(1.0f), FloatL(1.0f)};
    FloatL alpha{1.0f};
};

inline bool hasMaps(const Material& m) {
    return m.diffuseMap.present() || m.specularMap.present() || m.emissionMap.present();
}

// Texture coordinates and their quad derivatives.
struct UvPack {
    FloatL u, v, dudx, dvdx, dudy, dvdy;
};

// Where the fragments' texture coordinates come from (false: the mesh has none, no maps).
inline bool textureCoordinates(const SceneView& view, const Fragments& f, const Material& m,
                               UvPack& out) {
    const Mesh& mesh = view.mesh(f);
    const uint32_t* idx = view.triangle(f);
    shading::UvT<FloatL> uv;
    if (m.mapping == TextureMapping::Uv) {
        if (mesh.uvs.size() != mesh.positions.size()) return false;
        const Vec2f a = mesh.uvs[idx[0]], b = mesh.uvs[idx[1]], c = mesh.uvs[idx[2]];
        uv = {f.b0 * a.x + f.b1 * b.x + f.b2 * c.x, f.b0 * a.y + f.b1 * b.y + f.b2 * c.y};
    } else {
        const Vec3L p =
            interpolate(f, mesh.positions[idx[0]], mesh.positions[idx[1]], mesh.positions[idx[2]]);
        Vec3L n{FloatL(0.0f), FloatL(0.0f), FloatL(0.0f)};
        if (mesh.normals.size() == mesh.positions.size())
            n = interpolate(f, mesh.normals[idx[0]], mesh.normals[idx[1]], mesh.normals[idx[2]]);
        uv = shading::mapUv(m.mapping, p, n, view.data(f).objectBounds);
    }
    out.u = uv.u;
    out.v = uv.v;
    out.dudx = raster::ddx(uv.u);
    out.dvdx = raster::ddx(uv.v);
    out.dudy = raster::ddy(uv.u);
    out.dvdy = raster::ddy(uv.v);
    const bool angular =
        m.mapping == TextureMapping::Cylindrical || m.mapping == TextureMapping::Spherical;
    if (angular) {
        out.dudx = shading::seamDerivative(out.dudx);
        out.dudy = shading::seamDerivative(out.dudy);
    }
    return true;
}

inline MapFactors sampleMaps(const SceneView& view, const Fragments& f, const Material& m,
                             const TextureContext& tc) {
    MapFactors out;
    UvPack uv;
    if (!hasMaps(m) || !textureCoordinates(view, f, m, uv)) return out;
    const auto sample = [&](const TextureSlot& slot) {
        return shading::sampleSlot((*tc.textures)[size_t(slot.texture)], slot, tc.filter, uv.u,
                                   uv.v, uv.dudx, uv.dvdx, uv.dudy, uv.dvdy);
    };
    if (m.diffuseMap.present()) {
        const shading::RgbaT<FloatL> t = sample(m.diffuseMap);
        out.diffuse = {t.r, t.g, t.b};
        out.alpha = t.a;
    }
    if (m.specularMap.present()) {
        const shading::RgbaT<FloatL> t = sample(m.specularMap);
        out.specular = {t.r, t.g, t.b};
    }
    if (m.emissionMap.present()) {
        const shading::RgbaT<FloatL> t = sample(m.emissionMap);
        out.emission = {t.r, t.g, t.b};
    }
    return out;
}

}  // namespace lucerna::pipelines
