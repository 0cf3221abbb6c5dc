// Small fixed-size vectors for the scene and io layers (AoS). Hot code converts them to SoA
// lanes (src/simd) at one boundary. Points, vectors and normals share one type; the transform
// functions say which one they treat (Transform::point / vector / normal).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace lucerna {

struct Vec2f {
    float x = 0, y = 0;
    constexpr Vec2f() = default;
    constexpr Vec2f(float x_, float y_) : x(x_), y(y_) {}
    constexpr float operator[](int i) const { return i == 0 ? x : y; }
    constexpr float& operator[](int i) { return i == 0 ? x : y; }
};

constexpr Vec2f operator+(Vec2f a, Vec2f b) {
    return {a.x + b.x, a.y + b.y};
}
constexpr Vec2f operator-(Vec2f a, Vec2f b) {
    return {a.x - b.x, a.y - b.y};
}
constexpr Vec2f operator*(Vec2f a, float s) {
    return {a.x * s, a.y * s};
}
constexpr Vec2f operator*(float s, Vec2f a) {
    return {a.x * s, a.y * s};
}
constexpr bool operator==(Vec2f a, Vec2f b) {
    return a.x == b.x && a.y == b.y;
}

struct Vec3f {
    float x = 0, y = 0, z = 0;
    constexpr Vec3f() = default;
    constexpr explicit Vec3f(float s) : x(s), y(s), z(s) {}
    constexpr Vec3f(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
    constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr Vec3f& operator+=(Vec3f b) {
        x += b.x;
        y += b.y;
        z += b.z;
        return *this;
    }
    constexpr Vec3f& operator-=(Vec3f b) {
        x -= b.x;
        y -= b.y;
        z -= b.z;
        return *this;
    }
    constexpr Vec3f& operator*=(float s) {
        x *= s;
        y *= s;
        z *= s;
        return *this;
    }
};

constexpr Vec3f operator+(Vec3f a, Vec3f b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
constexpr Vec3f operator-(Vec3f a, Vec3f b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
constexpr Vec3f operator-(Vec3f a) {
    return {-a.x, -a.y, -a.z};
}
constexpr Vec3f operator*(Vec3f a, float s) {
    return {a.x * s, a.y * s, a.z * s};
}
constexpr Vec3f operator*(float s, Vec3f a) {
    return {a.x * s, a.y * s, a.z * s};
}
constexpr Vec3f operator/(Vec3f a, float s) {
    return {a.x / s, a.y / s, a.z / s};
}
// Component-wise product: the lecture's ⊗ for colours.
constexpr Vec3f operator*(Vec3f a, Vec3f b) {
    return {a.x * b.x, a.y * b.y, a.z * b.z};
}
constexpr bool operator==(Vec3f a, Vec3f b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
}

constexpr float dot(Vec3f a, Vec3f b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
constexpr Vec3f cross(Vec3f a, Vec3f b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(Vec3f a) {
    return std::sqrt(dot(a, a));
}
// Unit vector along a; the zero vector stays zero (never NaN).
inline Vec3f normalize(Vec3f a) {
    float len2 = dot(a, a);
    return len2 > 0 ? a * (1.0f / std::sqrt(len2)) : Vec3f{};
}
constexpr Vec3f min(Vec3f a, Vec3f b) {
    return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
constexpr Vec3f max(Vec3f a, Vec3f b) {
    return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
constexpr Vec3f lerp(Vec3f a, Vec3f b, float t) {
    return a + (b - a) * t;
}
inline bool isFinite(Vec3f a) {
    return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}
constexpr float maxComponent(Vec3f a) {
    return std::max(a.x, std::max(a.y, a.z));
}

// Linear RGB colour; components multiply component-wise.
using Color3f = Vec3f;

struct Vec4f {
    float x = 0, y = 0, z = 0, w = 0;
    constexpr Vec4f() = default;
    constexpr Vec4f(float x_, float y_, float z_, float w_) : x(x_), y(y_), z(z_), w(w_) {}
    constexpr Vec4f(Vec3f v, float w_) : x(v.x), y(v.y), z(v.z), w(w_) {}
    constexpr Vec3f xyz() const { return {x, y, z}; }
    constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : (i == 2 ? z : w)); }
    constexpr float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : (i == 2 ? z : w)); }
};

constexpr Vec4f operator+(Vec4f a, Vec4f b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w};
}
constexpr Vec4f operator-(Vec4f a, Vec4f b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z, a.w - b.w};
}
constexpr Vec4f operator*(Vec4f a, float s) {
    return {a.x * s, a.y * s, a.z * s, a.w * s};
}
constexpr bool operator==(Vec4f a, Vec4f b) {
    return a.x == b.x && a.y == b.y && a.z == b.z && a.w == b.w;
}

constexpr float kPi = 3.14159265358979323846f;
constexpr float radians(float deg) {
    return deg * (kPi / 180.0f);
}
constexpr float degrees(float rad) {
    return rad * (180.0f / kPi);
}

}  // namespace lucerna
