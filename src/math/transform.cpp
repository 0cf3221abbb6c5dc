#include "math/transform.h"

#include <cmath>

namespace lucerna {

Mat4f transpose(const Mat4f& a) {
    Mat4f r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) r.m[i][j] = a.m[j][i];
    return r;
}

Mat4f inverse(const Mat4f& a, bool* ok) {
    // Cofactor expansion by 2×2 sub-determinants (Laplace), in double for accuracy.
    const auto& m = a.m;
    double s0 = double(m[0][0]) * m[1][1] - double(m[1][0]) * m[0][1];
    double s1 = double(m[0][0]) * m[1][2] - double(m[1][0]) * m[0][2];
    double s2 = double(m[0][0]) * m[1][3] - double(m[1][0]) * m[0][3];
    double s3 = double(m[0][1]) * m[1][2] - double(m[1][1]) * m[0][2];
    double s4 = double(m[0][1]) * m[1][3] - double(m[1][1]) * m[0][3];
    double s5 = double(m[0][2]) * m[1][3] - double(m[1][2]) * m[0][3];
    double c5 = double(m[2][2]) * m[3][3] - double(m[3][2]) * m[2][3];
    double c4 = double(m[2][1]) * m[3][3] - double(m[3][1]) * m[2][3];
    double c3 = double(m[2][1]) * m[3][2] - double(m[3][1]) * m[2][2];
    double c2 = double(m[2][0]) * m[3][3] - double(m[3][0]) * m[2][3];
    double c1 = double(m[2][0]) * m[3][2] - double(m[3][0]) * m[2][2];
    double c0 = double(m[2][0]) * m[3][1] - double(m[3][0]) * m[2][1];
    double det = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0;
    Mat4f r;
    if (det == 0 || !std::isfinite(det)) {
        for (auto& row : r.m)
            for (float& v : row) v = 0;
        if (ok) *ok = false;
        return r;
    }
    double inv = 1.0 / det;
    r.m[0][0] = float((m[1][1] * c5 - m[1][2] * c4 + m[1][3] * c3) * inv);
    r.m[0][1] = float((-m[0][1] * c5 + m[0][2] * c4 - m[0][3] * c3) * inv);
    r.m[0][2] = float((m[3][1] * s5 - m[3][2] * s4 + m[3][3] * s3) * inv);
    r.m[0][3] = float((-m[2][1] * s5 + m[2][2] * s4 - m[2][3] * s3) * inv);
    r.m[1][0] = float((-m[1][0] * c5 + m[1][2] * c2 - m[1][3] * c1) * inv);
    r.m[1][1] = float((m[0][0] * c5 - m[0][2] * c2 + m[0][3] * c1) * inv);
    r.m[1][2] = float((-m[3][0] * s5 + m[3][2] * s2 - m[3][3] * s1) * inv);
    r.m[1][3] = float((m[2][0] * s5 - m[2][2] * s2 + m[2][3] * s1) * inv);
    r.m[2][0] = float((m[1][0] * c4 - m[1][1] * c2 + m[1][3] * c0) * inv);
    r.m[2][1] = float((-m[0][0] * c4 + m[0][1] * c2 - m[0][3] * c0) * inv);
    r.m[2][2] = float((m[3][0] * s4 - m[3][1] * s2 + m[3][3] * s0) * inv);
    r.m[2][3] = float((-m[2][0] * s4 + m[2][1] * s2 - m[2][3] * s0) * inv);
    r.m[3][0] = float((-m[1][0] * c3 + m[1][1] * c1 - m[1][2] * c0) * inv);
    r.m[3][1] = float((m[0][0] * c3 - m[0][1] * c1 + m[0][2] * c0) * inv);
    r.m[3][2] = float((-m[3][0] * s3 + m[3][1] * s1 - m[3][2] * s0) * inv);
    r.m[3][3] = float((m[2][0] * s3 - m[2][1] * s1 + m[2][2] * s0) * inv);
    if (ok) *ok = true;
    return r;
}

Mat4f translate(Vec3f t) {
    Mat4f r;
    for (int i = 0; i < 3; ++i) r.m[i][3] = t[i];
    return r;
}

Mat4f scale(Vec3f s) {
    Mat4f r;
    for (int i = 0; i < 3; ++i) r.m[i][i] = s[i];
    return r;
}

Mat4f rotate(float angleDeg, Vec3f axis) {
    Vec3f a = normalize(axis);
    float s = std::sin(radians(angleDeg)), c = std::cos(radians(angleDeg)), t = 1 - c;
    Mat4f r;
    r.m[0][0] = t * a.x * a.x + c;
    r.m[0][1] = t * a.x * a.y - s * a.z;
    r.m[0][2] = t * a.x * a.z + s * a.y;
    r.m[1][0] = t * a.x * a.y + s * a.z;
    r.m[1][1] = t * a.y * a.y + c;
    r.m[1][2] = t * a.y * a.z - s * a.x;
    r.m[2][0] = t * a.x * a.z - s * a.y;
    r.m[2][1] = t * a.y * a.z + s * a.x;
    r.m[2][2] = t * a.z * a.z + c;
    return r;
}

Mat4f lookAt(Vec3f eye, Vec3f target, Vec3f up) {
    Vec3f f = normalize(target - eye);
    Vec3f s = normalize(cross(f, up));
    Vec3f u = cross(s, f);
    Mat4f r;
    r.m[0][0] = s.x;
    r.m[0][1] = s.y;
    r.m[0][2] = s.z;
    r.m[0][3] = -dot(s, eye);
    r.m[1][0] = u.x;
    r.m[1][1] = u.y;
    r.m[1][2] = u.z;
    r.m[1][3] = -dot(u, eye);
    r.m[2][0] = -f.x;
    r.m[2][1] = -f.y;
    r.m[2][2] = -f.z;
    r.m[2][3] = dot(f, eye);
    return r;
}

Mat4f perspective(float fovYDeg, float aspect, float zNear, float zFar) {
    float f = 1.0f / std::tan(radians(fovYDeg) * 0.5f);
    Mat4f r;
    r.m[0][0] = f / aspect;
    r.m[1][1] = f;
    r.m[2][2] = (zFar + zNear) / (zNear - zFar);
    r.m[2][3] = 2 * zFar * zNear / (zNear - zFar);
    r.m[3][2] = -1;
    r.m[3][3] = 0;
    return r;
}

Mat4f orthographic(float left, float right, float bottom, float top, float zNear, float zFar) {
    Mat4f r;
    r.m[0][0] = 2 / (right - left);
    r.m[1][1] = 2 / (top - bottom);
    r.m[2][2] = -2 / (zFar - zNear);
    r.m[0][3] = -(right + left) / (right - left);
    r.m[1][3] = -(top + bottom) / (top - bottom);
    r.m[2][3] = -(zFar + zNear) / (zFar - zNear);
    return r;
}

Mat4f normalMatrix(const Mat4f& worldFromObject) {
    Mat4f linear = worldFromObject;
    for (int i = 0; i < 3; ++i) linear.m[i][3] = linear.m[3][i] = 0;
    linear.m[3][3] = 1;
    return transpose(inverse(linear));
}

Bounds3f transformBounds(const Mat4f& m, const Bounds3f& b) {
    Bounds3f r;
    if (b.empty()) return r;
    for (int i = 0; i < 8; ++i) r.expand(m.point(b.corner(i)));
    return r;
}

}  // namespace lucerna
