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

#include <cmath>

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

}  // namespace lucerna::global
