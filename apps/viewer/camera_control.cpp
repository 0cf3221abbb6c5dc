#include "camera_control.h"

#include <algorithm>
#include <cmath>

namespace lucerna::viewer {

void CameraControl::reset(const Camera& camera, const Bounds3f& scene) {
    base_ = camera;
    scene_ = scene;
    eye_ = camera.eye;
    up_ = normalize(camera.up);
    // Two axes across `up`: a_ the direction of yaw 0, b_ = up × a_ that of yaw 90°.
    const Vec3f ref = std::fabs(up_.x) < 0.9f ? Vec3f{1, 0, 0} : Vec3f{0, 0, 1};
    a_ = normalize(cross(ref, up_));
    b_ = cross(up_, a_);
    const Vec3f view = camera.target - camera.eye;
    focus = std::max(length(view), 1e-3f);
    const Vec3f f = view / focus;
    pitch_ = std::clamp(std::asin(std::clamp(dot(f, up_), -1.0f, 1.0f)), -kMaxPitch, kMaxPitch);
    yaw_ = std::atan2(dot(f, b_), dot(f, a_));
    const float diagonal = scene.empty() ? 10.0f : length(scene.extent());
    speed = std::max(diagonal / 8.0f, 1e-3f);
}

Vec3f CameraControl::forwardDir() const {
    const float c = std::cos(pitch_);
    return a_ * (c * std::cos(yaw_)) + b_ * (c * std::sin(yaw_)) + up_ * std::sin(pitch_);
}

void CameraControl::turn(float yaw, float pitch) {
    rotate(yaw, pitch, mode == Mode::Orbit);
}

void CameraControl::rotate(float yaw, float pitch, bool aboutTarget) {
    const Vec3f target = eye_ + forwardDir() * focus;
    yaw_ = std::remainder(yaw_ + yaw, 6.2831853f);
    pitch_ = std::clamp(pitch_ + pitch, -kMaxPitch, kMaxPitch);
    if (aboutTarget) eye_ = target - forwardDir() * focus;
}

void CameraControl::update(const CameraInput& in) {
    const float scale = (in.slow ? 0.25f : 1.0f) * (in.fast ? 4.0f : 1.0f);
    // Yaw grows towards b_ = up × a_, which is the screen's left (right is forward × up).
    // Looking (right drag) turns the view about the eye in both modes: dragging right turns it
    // right, dragging up looks up.
    if (in.lookDx != 0 || in.lookDy != 0)
        rotate(-in.lookDx * kRadiansPerPixel, -in.lookDy * kRadiansPerPixel, false);
    if (mode == Mode::Fly) {
        if (in.wheel != 0) speed = std::clamp(speed * std::pow(1.25f, in.wheel), 1e-4f, 1e5f);
    } else {
        // Dragging right carries the eye right around the target (the view turns left to keep
        // it centred); dragging down raises the eye, looking down at the target.
        if (in.orbitDx != 0 || in.orbitDy != 0)
            turn(in.orbitDx * kRadiansPerPixel * scale, -in.orbitDy * kRadiansPerPixel * scale);
        if (in.wheel != 0) {
            const Vec3f target = eye_ + forwardDir() * focus;
            focus = std::clamp(focus * std::pow(0.85f, in.wheel * scale), 1e-3f, 1e6f);
            eye_ = target - forwardDir() * focus;
        }
    }
    const Vec3f f = forwardDir();
    const Vec3f r = normalize(cross(f, up_));
    Vec3f move{0, 0, 0};
    if (in.forward) move += f;
    if (in.back) move -= f;
    if (in.right) move += r;
    if (in.left) move -= r;
    if (in.up) move += up_;
    if (in.down) move -= up_;
    eye_ += move * (speed * scale * in.dt);  // the target moves with the eye in both modes
}

void CameraControl::frame(const Bounds3f& bounds, float aspect) {
    if (bounds.empty()) return;
    mode = Mode::Orbit;
    const Vec3f center = bounds.center();
    const float radius = std::max(0.5f * length(bounds.extent()), 1e-3f);
    if (base_.projection == Camera::Projection::Orthographic) {
        base_.orthoHeight = 2.2f * radius / std::min(1.0f, std::max(aspect, 1e-3f));
        focus = 2.0f * radius;
    } else {
        const float halfY = 0.5f * base_.fovYDeg * 3.14159265f / 180.0f;
        const float halfX = std::atan(std::tan(halfY) * std::max(aspect, 1e-3f));
        focus = 1.05f * radius / std::sin(std::min(halfX, halfY));
    }
    eye_ = center - forwardDir() * focus;
    // Planes that hold the whole sphere from here, as far as the base camera allows.
    base_.zFar = std::max(base_.zFar, focus + 2.0f * radius);
}

Camera CameraControl::camera() const {
    Camera c = base_;
    c.eye = eye_;
    c.target = eye_ + forwardDir() * focus;
    c.up = up_;
    return c;
}

}  // namespace lucerna::viewer
