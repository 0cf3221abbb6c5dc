// What a light is (DESIGN §4): a closed set of shapes in a std::variant, and the colour,
// intensity and attenuation every light shares. Directions point the way light travels.
#pragma once

#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <variant>

#include "core/enum_names.h"
#include "math/vec.h"

namespace lucerna {

// Parallel rays of constant intensity (the sun). Attenuation does not apply.
struct DirectionalLight {
    Vec3f direction{0, -1, 0};
};

// Emits equally in all directions from a point.
struct PointLight {
    Vec3f position{0, 0, 0};
};

// A point light restricted to a cone about `direction`.
struct SpotLight {
    enum class Cone {
        OpenGL,  // hard cutoff at cutoffDeg, intensity max(d·l, 0)^exponent inside
        Smooth   // glTF: 1 inside innerDeg, smoothstep-like falloff to 0 at outerDeg
    };
    Vec3f position{0, 0, 0};
    Vec3f direction{0, 0, -1};
    Cone cone = Cone::Smooth;
    float cutoffDeg = 30.0f;  // OpenGL half-angle
    float exponent = 0.0f;    // OpenGL spot exponent
    float innerDeg = 0.0f;    // glTF innerConeAngle, in degrees
    float outerDeg = 45.0f;   // glTF outerConeAngle, in degrees
};

// A one-sided emitting rectangle or disk, facing along `normal`. The rasterizer evaluates its
// direct light at `samples` points on the area.
struct AreaLight {
    enum class Shape { Rectangle, Disk };
    Shape shape = Shape::Rectangle;
    Vec3f position{0, 0, 0};  // centre
    Vec3f normal{0, -1, 0};   // emitting side
    Vec3f uAxis{1, 0, 0};     // rectangle: unit direction of its first side (⟂ normal)
    float halfWidth = 0.5f;   // rectangle: half size along uAxis
    float halfHeight = 0.5f;  // rectangle: half size along normal × uAxis
    float radius = 0.5f;      // disk radius
    int samples = 16;
    bool twoSided = false;
};

using LightShape = std::variant<DirectionalLight, PointLight, SpotLight, AreaLight>;

// The kind of a LightShape, by name: the `type` of a light in scene files and saved views.
enum class LightType { Directional, Point, Spot, Area };  // LightShape's order
constexpr LightType lightTypeOf(const LightShape& shape) {
    return LightType(shape.index());
}
static_assert(
    std::variant_size_v<LightShape> == 4 &&
    std::is_same_v<std::variant_alternative_t<size_t(LightType::Area), LightShape>, AreaLight>);

// Distance attenuation att(d), optionally times the range window
// clamp(1 − (d/range)⁴, 0, 1)² (glTF KHR_lights_punctual) when `range` is finite, so that a
// light contributes exactly zero beyond its range.
struct Attenuation {
    enum class Model {
        None,           // 1
        InverseSquare,  // 1 / d²
        Polynomial      // 1 / (kc + kl·d + kq·d²), OpenGL
    };
    Model model = Model::None;
    float constant = 1.0f;                                 // kc
    float linear = 0.0f;                                   // kl
    float quadratic = 0.0f;                                // kq
    float range = std::numeric_limits<float>::infinity();  // world units; inf: no window

    bool finiteRange() const { return range < std::numeric_limits<float>::infinity(); }
};

inline constexpr EnumName<LightType> kLightTypeNames[] = {{LightType::Directional, "directional"},
                                                          {LightType::Point, "point"},
                                                          {LightType::Spot, "spot"},
                                                          {LightType::Area, "area"}};
constexpr EnumInfo<LightType> enumInfo(LightType) {
    return {"light type", kLightTypeNames};
}

inline constexpr EnumName<SpotLight::Cone> kSpotConeNames[] = {{SpotLight::Cone::OpenGL, "opengl"},
                                                               {SpotLight::Cone::Smooth, "smooth"}};
constexpr EnumInfo<SpotLight::Cone> enumInfo(SpotLight::Cone) {
    return {"spot cone", kSpotConeNames};
}

inline constexpr EnumName<AreaLight::Shape> kAreaShapeNames[] = {
    {AreaLight::Shape::Rectangle, "rectangle"}, {AreaLight::Shape::Disk, "disk"}};
constexpr EnumInfo<AreaLight::Shape> enumInfo(AreaLight::Shape) {
    return {"area light shape", kAreaShapeNames};
}

inline constexpr EnumName<Attenuation::Model> kAttenuationNames[] = {
    {Attenuation::Model::None, "none"},
    {Attenuation::Model::InverseSquare, "inverse-square"},
    {Attenuation::Model::Polynomial, "polynomial"}};
constexpr EnumInfo<Attenuation::Model> enumInfo(Attenuation::Model) {
    return {"attenuation model", kAttenuationNames};
}

struct Light {
    std::string name;
    LightShape shape = PointLight{};
    // Per-term colours, linear RGB (OpenGL's GL_AMBIENT/DIFFUSE/SPECULAR). A light of one
    // colour s sets diffuse = specular = s and ambient = 0.
    Color3f ambient{0.0f};
    Color3f diffuse{1.0f};
    Color3f specular{1.0f};
    float intensity = 1.0f;  // scales all three
    Attenuation attenuation;
    bool castsShadows = true;

    void setColor(Color3f c) { diffuse = specular = c; }
};

// The light as one homogeneous world point, the centre of a hard shadow (shadow volumes, planar
// projection): (position, 1) for point and spot lights and an area light's centre, (unit
// direction towards the light, 0) for a directional one. Throws Error naming `technique` and
// the light's index for a zero or non-finite direction or a non-finite position.
inline Vec4f homogeneousPosition(const Light& light, int index, const char* technique) {
    if (const auto* d = std::get_if<DirectionalLight>(&light.shape)) {
        const float len = length(d->direction);
        if (!(len > 0.0f) || !std::isfinite(len))
            fail("{}: directional light {} has a zero or non-finite direction", technique, index);
        const Vec3f towards = d->direction * (-1.0f / len);
        return {towards.x, towards.y, towards.z, 0.0f};
    }
    Vec3f p;
    if (const auto* pl = std::get_if<PointLight>(&light.shape))
        p = pl->position;
    else if (const auto* s = std::get_if<SpotLight>(&light.shape))
        p = s->position;
    else
        p = std::get<AreaLight>(light.shape).position;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        fail("{}: light {} has a non-finite position", technique, index);
    return {p.x, p.y, p.z, 1.0f};
}

}  // namespace lucerna
