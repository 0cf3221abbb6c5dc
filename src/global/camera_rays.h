// The camera's rays for the ray-traced methods, 16 at a time: a pinhole (Whitted) or a thin lens
// (distributed ray tracing's depth of field), with each ray's differentials for texture
// filtering.
//
// Pinhole: the ray through image point (x, y) (pixels, row 0 at the top, pixel centres at
// +0.5), with a direction whose forward component is 1, so t is the view-space depth and
// [zNear, zFar] the rasterizer's depth range (raytrace/primary_hits.h does the same).
// Thin lens (R. Cook, T. Porter, L. Carpenter, "Distributed Ray Tracing", SIGGRAPH 1984;
// M. Potmesil, I. Chakravarty, "A Lens and Aperture Camera Model for Synthetic Image
// Generation", SIGGRAPH 1981): the ray starts at a point of the lens disk of diameter
// Camera::aperture (in the camera's right/up plane, drawn by Shirley–Chiu's concentric map) and
// passes through the pinhole ray's point on the plane in focus at depth Camera::focusPlane(),
// which therefore stays sharp; a point at depth z spreads over a circle of confusion of diameter
// aperture·|z − focus|/z on that plane. Orthographic cameras have no lens.
// Differentials (Igehy 1999): ∂D/∂x, ∂D/∂y of the pinhole rays (∂O = 0), or ∂O of the
// orthographic ones; the lens does not change them (the footprint of the pixel, not the blur).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/parallel.h"
#include "global/trace_scene.h"
#include "math/sampling.h"
#include "scene/camera.h"

namespace lucerna::global {

struct CameraRays {
    Vec3f eye, forward, right, up;
    float halfWidth = 1, halfHeight = 1;  // perspective: tan(fov/2)·(aspect, 1); ortho: world
    bool orthographic = false;
    float zNear = 0.1f, zFar = 1000.0f;
    float lensRadius = 0, focus = 1;
    int width = 1, height = 1;

    CameraRays(const Camera& c, int w, int h) : width(w), height(h) {
        forward = normalize(c.target - c.eye);
        right = normalize(cross(forward, c.up));
        up = cross(right, forward);
        eye = c.eye;
        const float aspect = float(w) / float(h);
        orthographic = c.projection == Camera::Projection::Orthographic;
        const float t = orthographic ? c.orthoHeight * 0.5f : std::tan(radians(c.fovYDeg) * 0.5f);
        halfWidth = t * aspect;
        halfHeight = t;
        zNear = c.zNear;
        zFar = c.zFar;
        lensRadius = orthographic ? 0.0f : 0.5f * c.aperture;
        focus = c.focusPlane();
    }

    // The ray through image point (x, y); lens: a point of [0, 1)² (ignored without aperture).
    void ray(float x, float y, Vec2f lens, Vec3f& origin, Vec3f& direction) const {
        const float ndcX = 2.0f * x / float(width) - 1.0f;
        const float ndcY = 1.0f - 2.0f * y / float(height);
        if (orthographic) {
            origin = eye + right * (ndcX * halfWidth) + up * (ndcY * halfHeight);
            direction = forward;
            return;
        }
        origin = eye;
        direction = forward + right * (ndcX * halfWidth) + up * (ndcY * halfHeight);
        if (lensRadius > 0) {
            const Vec2f d = concentricDisk(lens.x, lens.y);
            const Vec3f offset = right * (d.x * lensRadius) + up * (d.y * lensRadius);
            // Through the pinhole ray's point at depth `focus`, forward component kept at 1.
            direction = direction - offset * (1.0f / focus);
            origin = eye + offset;
        }
    }

    // The pixel-centre rays of the 4×4 block at (bx, by), as the tracers build them at one
    // sample per pixel: lane j is pixel (bx + j % 4, by + j / 4); lanes outside the image are
    // inactive (`active`).
    RayL blockRays(int bx, int by, MaskL& active) const {
        alignas(64) float o[3][simd::kLanes], d[3][simd::kLanes];
        uint32_t bits = 0;
        for (int j = 0; j < simd::kLanes; ++j) {
            const int x = bx + (j & 3), y = by + (j >> 2);
            Vec3f origin{0, 0, 0}, direction{0, 0, 1};
            if (x < width && y < height) {
                ray(float(x) + 0.5f, float(y) + 0.5f, {0.5f, 0.5f}, origin, direction);
                bits |= 1u << j;
            }
            for (int c = 0; c < 3; ++c) o[c][j] = origin[c], d[c][j] = direction[c];
        }
        RayL r;
        r.origin = {simd::load(o[0]), simd::load(o[1]), simd::load(o[2])};
        r.direction = {simd::load(d[0]), simd::load(d[1]), simd::load(d[2])};
        r.tnear = FloatL(zNear);
        r.tfar = FloatL(zFar);
        active = simd::maskFromBits(bits);
        return r;
    }

    // The differentials of every ray (the same for all pixels of a pinhole or orthographic
    // camera).
    RayDifferentialsL differentials() const {
        const Vec3f dx = right * (2.0f * halfWidth / float(width));
        const Vec3f dy = up * (-2.0f * halfHeight / float(height));
        const Vec3L zero = shading::broadcast<FloatL>(Vec3f{0, 0, 0});
        if (orthographic)
            return {shading::broadcast<FloatL>(dx), shading::broadcast<FloatL>(dy), zero, zero};
        return {zero, zero, shading::broadcast<FloatL>(dx), shading::broadcast<FloatL>(dy)};
    }
};

// The tracers' order: tiles of kTracerTile² pixels in parallel (grain 1), in each tile the 4×4
// blocks row by row; f(bx, by) for every block, under FlushDenormals.
inline constexpr int kTracerTile = 16;
template <class F>
void forEachBlock(const CameraRays& camera, const ThreadPool& pool, F&& f) {
    const int tilesX = (camera.width + kTracerTile - 1) / kTracerTile;
    const int tilesY = (camera.height + kTracerTile - 1) / kTracerTile;
    pool.parallelFor(int64_t(tilesX) * tilesY, 1, [&](int64_t begin, int64_t end) {
        simd::FlushDenormals ftz;
        for (int64_t t = begin; t < end; ++t) {
            const int x0 = int(t % tilesX) * kTracerTile, y0 = int(t / tilesX) * kTracerTile;
            for (int by = y0; by < std::min(y0 + kTracerTile, camera.height); by += 4)
                for (int bx = x0; bx < std::min(x0 + kTracerTile, camera.width); bx += 4) f(bx, by);
        }
    });
}

}  // namespace lucerna::global
