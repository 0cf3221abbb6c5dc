#include "scene/camera.h"

#include <cmath>

#include "core/error.h"

namespace lucerna {

Mat4f Camera::clipFromView(float aspect) const {
    if (projection == Projection::Orthographic) {
        float h = orthoHeight * 0.5f, w = h * aspect;
        return orthographic(-w, w, -h, h, zNear, zFar);
    }
    return perspective(fovYDeg, aspect, zNear, zFar);
}

void Camera::validate(const std::string& context) const {
    if (!isFinite(eye) || !isFinite(target) || !isFinite(up))
        fail("{}: camera '{}' has a NaN or infinite eye, target or up", context, name);
    Vec3f forward = target - eye;
    if (dot(forward, forward) == 0)
        fail("{}: camera '{}' has eye == target, expected distinct points", context, name);
    if (length(cross(normalize(forward), normalize(up))) < 1e-6f)
        fail("{}: camera '{}' up vector is zero or parallel to the view direction", context, name);
    if (!(zFar > zNear) || !std::isfinite(zFar))
        fail("{}: camera '{}' far ({}) must be finite and greater than near ({})", context, name,
             zFar, zNear);
    if (projection == Projection::Perspective) {
        if (!(zNear > 0))
            fail("{}: camera '{}' near must be > 0 for a perspective camera, got {}", context, name,
                 zNear);
        if (!(fovYDeg > 0 && fovYDeg < 180))
            fail("{}: camera '{}' fov must be in (0, 180) degrees, got {}", context, name, fovYDeg);
    } else if (!(orthoHeight > 0) || !std::isfinite(orthoHeight)) {
        fail("{}: camera '{}' orthographic height must be > 0, got {}", context, name, orthoHeight);
    }
}

}  // namespace lucerna
