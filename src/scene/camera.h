// Perspective or orthographic camera placed by eye / target / up. View space looks down −z;
// projection is OpenGL's (DESIGN §4).
#pragma once

#include <span>
#include <string>

#include "core/enum_names.h"
#include "math/transform.h"

namespace lucerna {

struct Camera {
    enum class Projection { Perspective, Orthographic };
    std::string name = "camera";
    Projection projection = Projection::Perspective;
    Vec3f eye{0, 0, 5};
    Vec3f target{0, 0, 0};
    Vec3f up{0, 1, 0};
    float fovYDeg = 45.0f;     // perspective: full vertical field of view
    float orthoHeight = 2.0f;  // orthographic: full height of the view volume in world units
    float zNear = 0.1f;
    float zFar = 1000.0f;
    // Thin lens (the ray-traced methods' depth of field; the rasterizer is a pinhole): the lens
    // diameter in world units (0: a pinhole, everything sharp) and the distance along the view
    // direction of the plane in focus (0: the distance from the eye to the target). A point at
    // depth z is blurred to a circle of diameter aperture·|z − focus|/z on the focus plane.
    float aperture = 0.0f;
    float focusDistance = 0.0f;
    float focusPlane() const { return focusDistance > 0 ? focusDistance : length(target - eye); }

    Mat4f viewFromWorld() const { return lookAt(eye, target, up); }
    Mat4f clipFromView(float aspect) const;
    Mat4f clipFromWorld(float aspect) const { return clipFromView(aspect) * viewFromWorld(); }

    // The largest far / near of a perspective camera: 2^24. OpenGL's window depth of a point
    // at distance z is far / (far − near) · (1 − near / z); beyond z = near · 2^24 it differs
    // from 1 by less than a float's 24-bit significand resolves, so it rounds to the far
    // plane's depth and the depth test drops it. Up to this ratio every point of the frustum
    // has a depth below the far plane's.
    static constexpr double kMaxFarOverNear = 16777216.0;

    // Throws Error naming `context` for a degenerate placement (eye == target, up parallel to
    // the view direction) or bad planes (near <= 0 for perspective, far <= near, fov outside
    // (0, 180)), or a depth range a float depth buffer cannot hold: perspective far / near
    // above kMaxFarOverNear, or a projection term 2·far·near / (far − near) that is not a
    // normal float; a negative or non-finite aperture or focus distance.
    void validate(const std::string& context) const;
};

inline constexpr EnumName<Camera::Projection> kProjectionNames[] = {
    {Camera::Projection::Perspective, "perspective"},
    {Camera::Projection::Orthographic, "orthographic"}};
constexpr EnumInfo<Camera::Projection> enumInfo(Camera::Projection) {
    return {"projection", kProjectionNames};
}

}  // namespace lucerna
