// The viewer's camera: fly mode (WASD moves, right-drag looks, wheel sets the speed) and orbit
// mode (left-drag orbits a target, wheel dollies, F frames the scene). Pure math on a Camera
// and the input of one frame, so it is tested without a window.
//
// The camera keeps its direction as yaw and pitch about the scene camera's up vector (any up,
// not only +y). In both modes `target` stays at `focus` units in front of the eye, so
// switching modes keeps the view.
#pragma once

#include "math/bounds.h"
#include "scene/camera.h"

namespace lucerna::viewer {

// What the user did during one frame.
struct CameraInput {
    float dt = 0;  // seconds since the last frame
    // Held keys: W S A D move along the view and sideways, E/Space up, Q down (fly mode; in
    // orbit mode they pan the target with the eye).
    bool forward = false, back = false, left = false, right = false, up = false, down = false;
    bool slow = false, fast = false;  // Shift ÷4, Ctrl ×4 (movement, orbit and dolly)
    float lookDx = 0, lookDy = 0;     // right-button drag, pixels (fly: turn the view)
    float orbitDx = 0, orbitDy = 0;   // left-button drag, pixels (orbit: turn about the target)
    float wheel = 0;                  // notches, positive away from the user
};

class CameraControl {
public:
    enum class Mode { Fly, Orbit };

    // Takes the camera's placement, lens and planes; `scene` sets the speed scale (its
    // diagonal crossed in about 8 s) and what F frames.
    void reset(const Camera& camera, const Bounds3f& scene);
    void update(const CameraInput& input);
    // Orbit target at the bounds' centre, eye far enough back that the bounding sphere fits
    // the vertical and horizontal field of view (aspect = width / height).
    void frame(const Bounds3f& bounds, float aspect);
    // Turns the view by radians about the up axis (yaw) and across it (pitch, kept within
    // ±89°), about the eye in fly mode and about the target in orbit mode.
    void turn(float yaw, float pitch);

    Camera camera() const;
    Mode mode = Mode::Orbit;
    float speed = 1;  // fly speed, world units per second (the wheel scales it)
    float focus = 1;  // distance from the eye to the target

    static constexpr float kRadiansPerPixel = 0.005f;
    static constexpr float kMaxPitch = 1.5533430f;  // 89°

private:
    Vec3f forwardDir() const;
    void rotate(float yaw, float pitch, bool aboutTarget);
    Camera base_;
    Vec3f eye_{0, 0, 5};
    Vec3f up_{0, 1, 0}, a_{1, 0, 0}, b_{0, 0, 1};  // up and two axes across it (yaw 0, 90°)
    float yaw_ = 0, pitch_ = 0;
    Bounds3f scene_;
};

}  // namespace lucerna::viewer
