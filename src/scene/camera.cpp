#include "scene/camera.h"

#include <cmath>
#include <limits>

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
    if (!(aperture >= 0) || !std::isfinite(aperture))
        fail("{}: camera '{}' aperture must be >= 0 (the lens diameter; 0: a pinhole), got {}",
             context, name, aperture);
    if (!(focusDistance >= 0) || !std::isfinite(focusDistance))
        fail("{}: camera '{}' focus_distance must be >= 0 (0: the distance to the target), got {}",
             context, name, focusDistance);
    if (!(zFar > zNear) || !std::isfinite(zFar))
        fail("{}: camera '{}' far ({}) must be finite and greater than near ({})", context, name,
             zFar, zNear);
    if (projection == Projection::Perspective) {
        if (!(zNear > 0))
            fail("{}: camera '{}' near must be > 0 for a perspective camera, got {}", context, name,
                 zNear);
        if (!(fovYDeg > 0 && fovYDeg < 180))
            fail("{}: camera '{}' fov must be in (0, 180) degrees, got {}", context, name, fovYDeg);
        const double ratio = double(zFar) / double(zNear);
        if (ratio > kMaxFarOverNear)
            fail(
                "{}: camera '{}' far / near is {:.3g} (near {}, far {}), more than the {} a float "
                "depth buffer resolves: raise near or lower far",
                context, name, ratio, zNear, zFar, kMaxFarOverNear);
        const double term = 2.0 * double(zFar) * double(zNear) / (double(zFar) - double(zNear));
        if (!(term >= double(std::numeric_limits<float>::min())) ||
            !(term <= double(std::numeric_limits<float>::max())))
            fail(
                "{}: camera '{}' near {} and far {} give a projection term 2·far·near / (far − "
                "near) of {:.3g}, outside the float range",
                context, name, zNear, zFar, term);
    } else if (!(orthoHeight > 0) || !std::isfinite(orthoHeight)) {
        fail("{}: camera '{}' orthographic height must be > 0, got {}", context, name, orthoHeight);
    }
}

}  // namespace lucerna
