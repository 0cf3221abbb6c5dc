// 4×4 matrices and the transforms built from them. Row-major storage, column vectors:
// p' = M·p, so `a * b` applies b first. Names follow destination-from-source
// (`viewFromWorld`, `clipFromView`). Projections use OpenGL's clip space: depth −w..w.
#pragma once

#include "math/bounds.h"
#include "math/vec.h"

namespace lucerna {

struct Mat4f {
    float m[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};

    static constexpr Mat4f identity() { return {}; }
    constexpr float operator()(int r, int c) const { return m[r][c]; }
    constexpr float& operator()(int r, int c) { return m[r][c]; }

    constexpr Vec4f operator*(Vec4f v) const {
        Vec4f r;
        for (int i = 0; i < 4; ++i)
            r[i] = m[i][0] * v.x + m[i][1] * v.y + m[i][2] * v.z + m[i][3] * v.w;
        return r;
    }
    // Transforms a point (w = 1) without the projective divide.
    constexpr Vec3f point(Vec3f p) const {
        return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
                m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
                m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
    }
    // Transforms a direction (w = 0).
    constexpr Vec3f vector(Vec3f v) const {
        return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
                m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
                m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
    }
};

constexpr Mat4f operator*(const Mat4f& a, const Mat4f& b) {
    Mat4f r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            float s = 0;
            for (int k = 0; k < 4; ++k) s += a.m[i][k] * b.m[k][j];
            r.m[i][j] = s;
        }
    return r;
}
constexpr bool operator==(const Mat4f& a, const Mat4f& b) {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            if (a.m[i][j] != b.m[i][j]) return false;
    return true;
}

Mat4f transpose(const Mat4f& a);
// General inverse (cofactors); a singular matrix returns all zeros and sets *ok to false.
Mat4f inverse(const Mat4f& a, bool* ok = nullptr);

Mat4f translate(Vec3f t);
Mat4f scale(Vec3f s);
// Rotation by angleDeg degrees about axis (right-handed).
Mat4f rotate(float angleDeg, Vec3f axis);
// Camera at eye looking at target: maps world to a view space that looks down −z.
Mat4f lookAt(Vec3f eye, Vec3f target, Vec3f up);
// OpenGL perspective: fovY in degrees, depth near..far maps to −1..1.
Mat4f perspective(float fovYDeg, float aspect, float zNear, float zFar);
// OpenGL orthographic projection of the view-space box.
Mat4f orthographic(float left, float right, float bottom, float top, float zNear, float zFar);

// Normal matrix: inverse transpose of the upper 3×3 (as a Mat4f with zero translation).
Mat4f normalMatrix(const Mat4f& worldFromObject);

Bounds3f transformBounds(const Mat4f& m, const Bounds3f& b);

}  // namespace lucerna
