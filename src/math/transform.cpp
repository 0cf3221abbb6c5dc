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
    // Cofactor expansion by 2×2 sub-determinants (Laplace), in double for accuracy. lo[p] and
    // hi[p] are the determinants of rows 0–1 and of rows 2–3 in the columns of pair p: (0, 1),
    // (0, 2), (0, 3), (1, 2), (1, 3), (2, 3).
    const auto& m = a.m;
    const auto pair = [](int x, int y) { return x == 0 ? y - 1 : x + y; };  // x < y
    double lo[6], hi[6];
    for (int x = 0; x < 4; ++x)
        for (int y = x + 1; y < 4; ++y) {
            lo[pair(x, y)] = double(m[0][x]) * m[1][y] - double(m[1][x]) * m[0][y];
            hi[pair(x, y)] = double(m[2][x]) * m[3][y] - double(m[3][x]) * m[2][y];
        }
    const double det = lo[0] * hi[5] - lo[1] * hi[4] + lo[2] * hi[3] + lo[3] * hi[2] -
                       lo[4] * hi[1] + lo[5] * hi[0];
    Mat4f r;
    if (det == 0 || !std::isfinite(det)) {
        for (auto& row : r.m)
            for (float& v : row) v = 0;
        if (ok) *ok = false;
        return r;
    }
    const double inv = 1.0 / det;
    // Row i of the inverse holds the cofactors of column i (the adjugate's transpose): entry j
    // expands along row j ^ 1 (1, 0, 3, 2) of the other three columns, with the sub-determinants
    // of the other two rows.
    for (int i = 0; i < 4; ++i) {
        int c[3], n = 0;
        for (int k = 0; k < 4; ++k)
            if (k != i) c[n++] = k;
        for (int j = 0; j < 4; ++j) {
            const auto& row = m[j ^ 1];
            const double* minor = j < 2 ? hi : lo;
            const double e = row[c[0]] * minor[pair(c[1], c[2])] -
                             row[c[1]] * minor[pair(c[0], c[2])] +
                             row[c[2]] * minor[pair(c[0], c[1])];
            r.m[i][j] = float(((i + j) % 2 ? -e : e) * inv);
        }
    }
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
