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

    Mat4f viewFromWorld() const { return lookAt(eye, target, up); }
    Mat4f clipFromView(float aspect) const;
    Mat4f clipFromWorld(float aspect) const { return clipFromView(aspect) * viewFromWorld(); }

    // Throws Error naming `context` for a degenerate placement (eye == target, up parallel to
    // the view direction) or bad planes (near <= 0 for perspective, far <= near, fov outside
    // (0, 180)).
    void validate(const std::string& context) const;
};

inline constexpr EnumName<Camera::Projection> kProjectionNames[] = {
    {Camera::Projection::Perspective, "perspective"},
    {Camera::Projection::Orthographic, "orthographic"}};
constexpr EnumInfo<Camera::Projection> enumInfo(Camera::Projection) {
    return {"projection", kProjectionNames};
}

}  // namespace lucerna
