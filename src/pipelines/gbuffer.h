// The G-buffer of deferred shading (the lecture's "Deferred shading": "a
// generalisation of the z-buffer" holding, per pixel, what the illumination equation needs of
// the surface seen there) and the geometry pass's fragment program that fills it.
//
// Layout: float32 planes in the frame buffer's block layout (raster/block.h: 64×64 tiles, 4×4
// blocks of 16 lanes), tile-major then channel-major, so a fragment pack writes 16 contiguous
// floats (one 64-byte line) per channel and the lighting pass reads a block with one aligned
// load per channel. Only pixels the geometry pass covered (frame-buffer depth < 1) are valid;
// the others hold stale values and are read only under a mask.
//
//   channel    planes  format           bytes/px  holds
//   depth         (1)  float32             (4)    the frame buffer's z-buffer (window depth,
//                                                 owned and counted by the frame buffer): which
//                                                 pixels hold a surface
//   position       3   float32 ×3          12     world position of the visible point, as
//                                                 forward shading interpolates it (see below)
//   normal         3   float32 ×3          12     world-space unit normal, interpolated,
//                                                 renormalised, flipped towards the viewer on
//                                                 back faces (exactly what forward shades with)
//   diffuse        3   float32 ×3          12     mD ⊗ diffuse map
//   specular       4   float32 ×3 + h      16     mS ⊗ specular map; h in the fourth plane (the
//                                                 lecture keeps h "in the alpha channel of mS")
//   ambient        3   float32 ×3         (12)    mA ⊗ diffuse map, only in frames where a light
//                                                 has an ambient colour lA (OpenGL-style
//                                                 lights): the per-light term lA⊗mA needs mA at
//                                                 lighting time
//   geometric      3   float32 ×3         (12)    the triangle's face normal cross(b − a, c − a)
//                                                 (any length), only with shadows: the shadow
//                                                 techniques' normal offset and slope bias need
//                                                 it (shadows/shadow_provider.h)
//   ------------------------------------------------------------------------------------------
//   G-buffer total    13 (16, 19) planes   52 (64, 76) bytes per pixel; 1280×720 = 240
//                                                 padded tiles: 51.1 MB (62.9 MB with one of
//                                                 ambient or shadows, 74.7 MB with both)
//   emission + ambient: the frame buffer's colour planes (RGBA float32, 16 bytes per pixel,
//                   owned by the frame buffer, not counted above). The geometry pass writes the
//                   light-independent part of the equation, E = mE ⊗ emission map + sA⊗mA,
//                   into them (the lecture's emission channel, with the scene's ambient term
//                   folded in, so mA is not needed later when no light has an ambient colour);
//                   the lighting pass adds every light's terms to it and then applies the fog.
//                   Its alpha is the opacity × diffuse-map alpha, as forward writes it.
//
// Why a position and not a depth: the classic layout stores one depth and rebuilds the point
// on the pixel-centre ray (4 bytes instead of 12). Forward shading, however, shades the point
// the raster core interpolates, and for long triangles clipped at the near plane (the atrium's
// gallery floors, 60 units from behind the eye into the distance) that point lies up to ~5
// pixels off the ray: the 1/512-pixel snap of the clipped vertex is amplified by the 1/w ratio
// of the triangle's ends (~500). Rebuilt points then differ from forward's by up to 0.03 in
// the image next to a strong light; the stored position matches forward bit for bit. The view
// depth D = −z_view the light volumes test is one dot product of it per pack.
//
// Precision: nothing is quantised, so the lighting pass evaluates the same equation on the same
// inputs as forward shading; only the order of the sums differs (light runs, E first): ~1e-6
// relative, far below 1/255 (tests/deferred_test.cpp compares the two pipelines).
//
// Cost of the geometry pass: the forward pass's rasterization, texture sampling and material
// fetch, then 13 (16) masked 64-byte stores per pack instead of the lighting; overdraw costs
// stores, not lighting.
#pragma once

#include <cstddef>

#include "core/aligned.h"
#include "pipelines/lit_program.h"
#include "raster/block.h"

namespace lucerna::pipelines {

// The channels of the G-buffer, in storage order (see the table above); the optional ones
// take a plane only in frames that need them.
enum class GChannel : int {
    PositionX,
    PositionY,
    PositionZ,
    NormalX,
    NormalY,
    NormalZ,
    DiffuseR,
    DiffuseG,
    DiffuseB,
    SpecularR,
    SpecularG,
    SpecularB,
    Shininess,
    AmbientR,  // optional: a light has an ambient colour
    AmbientG,
    AmbientB,
    GeometricX,  // optional: shadows
    GeometricY,
    GeometricZ,
};
inline constexpr int kGBufferChannels = 19;

class GBuffer {
public:
    // Sizes the planes for `tiles` 64×64 tiles (the frame buffer's tileCount()), with the mA
    // planes when `ambient` and the geometric normal when `geometric`. Keeps its storage when
    // it does not grow.
    void resize(int tiles, bool ambient, bool geometric) {
        tiles_ = tiles;
        planes_ = 0;
        for (int c = 0; c < kGBufferChannels; ++c) {
            const bool optionalAmbient =
                c >= int(GChannel::AmbientR) && c <= int(GChannel::AmbientB);
            const bool optionalGeometric = c >= int(GChannel::GeometricX);
            const bool present = (!optionalAmbient || ambient) && (!optionalGeometric || geometric);
            index_[c] = present ? planes_++ : -1;
        }
        data_.resize(size_t(tiles_) * size_t(planes_) * raster::kPixelsPerTile);
    }
    bool has(GChannel c) const { return index_[int(c)] >= 0; }
    int planes() const { return planes_; }
    // The plane of `channel` in `tile` (a present one): kPixelsPerTile floats in block layout.
    float* plane(int tile, GChannel channel) {
        return data_.data() + (size_t(tile) * size_t(planes_) + size_t(index_[int(channel)])) *
                                  raster::kPixelsPerTile;
    }
    const float* plane(int tile, GChannel channel) const {
        return data_.data() + (size_t(tile) * size_t(planes_) + size_t(index_[int(channel)])) *
                                  raster::kPixelsPerTile;
    }
    size_t bytesPerPixel() const { return size_t(planes_) * sizeof(float); }
    // The planes in use (the padded tiles included).
    size_t memoryBytes() const {
        return size_t(tiles_) * size_t(raster::kPixelsPerTile) * bytesPerPixel();
    }

private:
    int tiles_ = 0, planes_ = 0;
    int index_[kGBufferChannels] = {};  // plane of each channel, −1: absent
    AlignedVector<float> data_;
};

// The geometry pass (Phong shading only, RenderSettings::validate): writes the G-buffer
// channels of the lanes that passed the depth test and returns E (see above) as the colour, so
// the pass's ordinary colour write fills the accumulation buffer. Early z and scene order come
// from the raster core: the last visible fragment of a pixel wins, as in forward shading.
// Views: Albedo returns mD ⊗ map unlit and writes no G-buffer (the vertex stage computed no
// positions); the term views return the selected part of E; GBufferEmission returns mE alone.
struct GBufferProgram {
    static constexpr bool kShades = true;
    SceneView view;
    const ShadingContext* ctx;
    GBuffer* gbuffer;
    int tilesX;  // the frame buffer's tiles per row

    // Packed calls (several triangles of a draw in one pack) without texture maps, which need
    // the quads' derivatives.
    bool packs(uint32_t drawId) const { return !hasMaps(view.material(drawId)); }

    LUCERNA_FLATTEN void shade(const Fragments& f, ColorL& out) const {
        using shading::broadcast;
        // The pack's G-buffer lines (first touched this frame, most of them): fetch them while
        // the attributes are interpolated.
        const int tile = (f.y / raster::kTileSize) * tilesX + f.x / raster::kTileSize;
        const int offset = raster::tileOffset(f.x % raster::kTileSize, f.y % raster::kTileSize);
        float* plane = gbuffer->plane(tile, GChannel::PositionX) + offset;
        for (int c = 0; c < gbuffer->planes(); ++c)
            simd::prefetch(plane + c * raster::kPixelsPerTile);
        const Material& m = view.material(f);
        const bool textured = hasMaps(m);
        const MapFactors maps = textured ? sampleMaps(view, f, m, ctx->textures) : MapFactors{};
        const FloatL alpha = FloatL(m.opacity) * maps.alpha;
        const Vec3L diffuse = broadcast<FloatL>(m.diffuse) * maps.diffuse;
        if (ctx->view == DebugView::Albedo) {
            out = {diffuse.x, diffuse.y, diffuse.z, alpha};
            return;
        }
        const Vec3L ambient = broadcast<FloatL>(m.ambient) * maps.diffuse;
        const Vec3L specular = broadcast<FloatL>(m.specular) * maps.specular;
        const Vec3L emission = broadcast<FloatL>(m.emission) * maps.emission;
        const Vec3L p = view.attribute(f, view.data(f).positions);
        const Vec3L n = view.normal(f);

        // The present channels, one plane after the other, kPixelsPerTile floats apart.
        const bool full = simd::all(f.active);
        const auto put = [&](const FloatL& v) __attribute__((always_inline)) {
            if (full) {
                simd::store(v, plane);
            } else {
                simd::store(simd::select(f.active, v, simd::load(plane)), plane);
            }
            plane += raster::kPixelsPerTile;
        };
        put(p.x), put(p.y), put(p.z);
        put(n.x), put(n.y), put(n.z);
        put(diffuse.x), put(diffuse.y), put(diffuse.z);
        put(specular.x), put(specular.y), put(specular.z), put(FloatL(m.shininess));
        if (gbuffer->has(GChannel::AmbientR)) put(ambient.x), put(ambient.y), put(ambient.z);
        if (gbuffer->has(GChannel::GeometricX)) {
            const Vec3L ng = view.faceNormal(f);
            put(ng.x), put(ng.y), put(ng.z);
        }

        // E: the part of the equation no light contributes to (the selected terms of it).
        const FloatL zero(0.0f);
        Vec3L e{zero, zero, zero};
        if (ctx->view == DebugView::GBufferEmission) {
            e = emission;
        } else {
            if (ctx->terms.ambient) e = e + ambient * broadcast<FloatL>(ctx->sceneAmbient);
            if (ctx->terms.emission) e = e + emission;
        }
        out = {e.x, e.y, e.z, alpha};
    }
};

}  // namespace lucerna::pipelines
