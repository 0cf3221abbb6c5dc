// Light preparation, the scalar reference and the SoA driver of the illumination kernel; the
// equation itself and its documentation are in illumination.h.
#include "shading/illumination.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "math/sampling.h"

namespace lucerna::shading {

namespace {

Vec3f unitOrFail(Vec3f v, const Light& light, const char* what) {
    if (!(dot(v, v) > 0) || !isFinite(v)) fail("light '{}': {} has zero length", light.name, what);
    return normalize(v);
}

// Colours, attenuation and range shared by every light kind.
PreparedLight prepareCommon(const Light& light, int source, float scale) {
    const Attenuation& a = light.attenuation;
    if (a.constant < 0 || a.linear < 0 || a.quadratic < 0)
        fail("light '{}': negative attenuation coefficient", light.name);
    if (!(a.range > 0)) fail("light '{}': range must be positive", light.name);
    PreparedLight p;
    p.source = source;
    p.model = a.model;
    const float s = light.intensity * scale;
    p.ambient = light.ambient * s;
    p.diffuse = light.diffuse * s;
    p.specular = light.specular * s;
    p.hasAmbient = maxComponent(max(p.ambient, -p.ambient)) > 0;
    switch (a.model) {
        case Attenuation::Model::None:
            p.kc = 1, p.kl = 0, p.kq = 0;
            break;
        case Attenuation::Model::InverseSquare:
            p.kc = 0, p.kl = 0, p.kq = 1;
            break;
        case Attenuation::Model::Polynomial:
            p.kc = a.constant, p.kl = a.linear, p.kq = a.quadratic;
            break;
    }
    if (a.finiteRange()) {
        p.range = a.range;
        p.range2 = a.range * a.range;
        p.invRange2 = 1.0f / p.range2;
    }
    return p;
}

void setLambertCone(PreparedLight& p, Vec3f normal, bool twoSided) {
    p.cone = PreparedLight::Cone::Lambert;
    p.axis = normal;
    p.twoSided = twoSided;
    p.coneScale = 1, p.coneOffset = 0, p.coneExponent = 1, p.cosCutoff = -2;
}

}  // namespace

AreaSurface areaSurface(const Light& light) {
    const auto* ar = std::get_if<AreaLight>(&light.shape);
    if (!ar) fail("light '{}' is not an area light", light.name);
    AreaSurface a;
    a.shape = ar->shape;
    a.centre = ar->position;
    a.normal = unitOrFail(ar->normal, light, "area normal");
    // Orthonormal frame (u, v, normal); uAxis is made perpendicular to the normal.
    Vec3f u = ar->uAxis - a.normal * dot(ar->uAxis, a.normal);
    if (!(dot(u, u) > 1e-12f))
        u = std::abs(a.normal.x) < 0.9f ? cross(a.normal, Vec3f{1, 0, 0})
                                        : cross(a.normal, Vec3f{0, 1, 0});
    a.u = normalize(u);
    a.v = cross(a.normal, a.u);
    a.halfWidth = ar->halfWidth;
    a.halfHeight = ar->halfHeight;
    a.radius = ar->radius;
    a.twoSided = ar->twoSided;
    return a;
}

float AreaSurface::area() const {
    return shape == AreaLight::Shape::Rectangle ? 4.0f * halfWidth * halfHeight
                                                : kPi * radius * radius;
}

Vec3f AreaSurface::point(Vec2f s) const {
    Vec3f offset;
    if (shape == AreaLight::Shape::Rectangle) {
        offset = u * ((2 * s.x - 1) * halfWidth) + v * ((2 * s.y - 1) * halfHeight);
    } else {
        const Vec2f disk = concentricDisk(s.x, s.y);
        offset = u * (disk.x * radius) + v * (disk.y * radius);
    }
    return centre + offset;
}

float AreaSurface::intersect(Vec3f origin, Vec3f direction, float tMax) const {
    const float dn = dot(direction, normal);
    if (!(std::abs(dn) > 1e-12f)) return -1.0f;
    if (!twoSided && dn >= 0) return -1.0f;  // the back of a one-sided emitter
    const float t = dot(centre - origin, normal) / dn;
    if (!(t > 0 && t < tMax)) return -1.0f;
    const Vec3f q = origin + direction * t - centre;
    const float a = dot(q, u), b = dot(q, v);
    const bool inside = shape == AreaLight::Shape::Rectangle
                            ? std::abs(a) <= halfWidth && std::abs(b) <= halfHeight
                            : a * a + b * b <= radius * radius;
    return inside ? t : -1.0f;
}

PreparedLight prepareAreaSample(const Light& light, int source, Vec3f position, float scale) {
    const auto* ar = std::get_if<AreaLight>(&light.shape);
    if (!ar) fail("light '{}' is not an area light", light.name);
    PreparedLight p = prepareCommon(light, source, scale);
    p.position = position;
    setLambertCone(p, unitOrFail(ar->normal, light, "area normal"), ar->twoSided);
    p.path = PreparedLight::Path::General;
    return p;
}

std::vector<PreparedLight> prepareLights(std::span<const Light> lights, int areaSamples) {
    std::vector<PreparedLight> out;
    out.reserve(lights.size());
    for (size_t i = 0; i < lights.size(); ++i) {
        const Light& light = lights[i];
        const int source = int(i);
        if (const auto* d = std::get_if<DirectionalLight>(&light.shape)) {
            PreparedLight p = prepareCommon(light, source, 1.0f);
            p.kind = PreparedLight::Kind::Directional;
            p.position = -unitOrFail(d->direction, light, "direction");
            p.w = 0;
            p.model = Attenuation::Model::None;  // parallel rays: no attenuation, no range
            p.kc = 1, p.kl = 0, p.kq = 0;
            p.range = p.range2 = std::numeric_limits<float>::infinity();
            p.invRange2 = 0;
            out.push_back(p);
        } else if (const auto* pt = std::get_if<PointLight>(&light.shape)) {
            PreparedLight p = prepareCommon(light, source, 1.0f);
            p.position = pt->position;
            out.push_back(p);
        } else if (const auto* sp = std::get_if<SpotLight>(&light.shape)) {
            PreparedLight p = prepareCommon(light, source, 1.0f);
            p.position = sp->position;
            p.axis = unitOrFail(sp->direction, light, "spot direction");
            if (sp->cone == SpotLight::Cone::OpenGL) {
                if (sp->cutoffDeg < 180.0f) {  // 180: OpenGL's "not a spot"
                    p.cone = PreparedLight::Cone::OpenGL;
                    p.spotExponent = sp->exponent;
                    p.cosCutoff = std::cos(radians(std::clamp(sp->cutoffDeg, 0.0f, 90.0f)));
                    p.coneScale = 1, p.coneOffset = 0, p.coneExponent = sp->exponent;
                }
            } else {
                p.cone = PreparedLight::Cone::Smooth;
                p.cosInner = std::cos(radians(sp->innerDeg));
                p.cosOuter = std::cos(radians(sp->outerDeg));
                p.coneScale = 1.0f / std::max(kMinConeWidth, p.cosInner - p.cosOuter);
                p.coneOffset = -p.cosOuter * p.coneScale;
                p.coneExponent = 2, p.cosCutoff = -2;
            }
            out.push_back(p);
        } else if (const auto* ar = std::get_if<AreaLight>(&light.shape)) {
            const int n = areaSamples > 0 ? areaSamples : ar->samples;
            if (n < 1) fail("light '{}': area light needs at least one sample", light.name);
            const AreaSurface surface = areaSurface(light);
            for (int k = 0; k < n; ++k) {
                const float su = (float(k) + 0.5f) / float(n), sv = radicalInverse2(uint32_t(k));
                out.push_back(
                    prepareAreaSample(light, source, surface.point({su, sv}), 1.0f / float(n)));
            }
        }
    }
    for (PreparedLight& p : out) {
        const bool point =
            p.kind == PreparedLight::Kind::Local && p.cone == PreparedLight::Cone::None;
        p.path = point && p.model == Attenuation::Model::InverseSquare ? PreparedLight::Path::Point
                 : point && p.model == Attenuation::Model::None ? PreparedLight::Path::Windowed
                                                                : PreparedLight::Path::General;
    }
    return out;
}

float referenceAttenuation(const PreparedLight& light, float d) {
    if (light.kind == PreparedLight::Kind::Directional) return 1;
    if (light.rangeLimited() && d >= light.range) return 0;
    float att = 1;
    if (light.model == Attenuation::Model::InverseSquare)
        att = 1 / (std::max(d, kMinDistance) * std::max(d, kMinDistance));
    else if (light.model == Attenuation::Model::Polynomial)
        att = 1 / std::max(light.kc + light.kl * d + light.kq * d * d, kMinDenominator);
    if (light.rangeLimited()) {
        const float q = d / light.range;
        const float window = std::clamp(1 - q * q * q * q, 0.0f, 1.0f);
        att *= window * window;
    }
    return att;
}

float referenceSpot(const PreparedLight& light, Vec3f l) {
    const float c = dot(-l, light.axis);  // cos of the angle between axis and light → point
    switch (light.cone) {
        case PreparedLight::Cone::None:
            return 1;
        case PreparedLight::Cone::OpenGL:
            return c >= light.cosCutoff ? std::pow(std::max(c, 0.0f), light.spotExponent) : 0;
        case PreparedLight::Cone::Smooth: {
            const float t = std::clamp((c - light.cosOuter) * light.coneScale, 0.0f, 1.0f);
            return t * t;
        }
        case PreparedLight::Cone::Lambert:
            return light.twoSided ? std::abs(c) : std::max(c, 0.0f);
    }
    return 1;
}

ScalarTerms shadeScalar(const SurfacePoint& s, Color3f sceneAmbient,
                        std::span<const PreparedLight> lights, SpecularModel model,
                        std::span<const float> shadow) {
    ScalarTerms I;
    I.emission = s.emission;               // mE
    I.ambient = sceneAmbient * s.ambient;  // sA⊗mA
    for (size_t k = 0; k < lights.size(); ++k) {
        const PreparedLight& light = lights[k];
        const Vec3f L = light.kind == PreparedLight::Kind::Directional
                            ? light.position
                            : light.position - s.position;
        const float d = length(L);
        const Vec3f l = normalize(L);
        const float factor = referenceAttenuation(light, d) * referenceSpot(light, l) *
                             (shadow.empty() ? 1.0f : shadow[k]);
        const float nl = dot(s.normal, l);
        I.ambient += factor * (light.ambient * s.ambient);
        I.diffuse += factor * (light.diffuse * s.diffuse) * std::max(nl, 0.0f);
        if (nl > 0) {  // f_k: no highlight on the unlit side
            const float sigma = model == SpecularModel::Phong
                                    ? dot(s.view, 2 * nl * s.normal - l)     // v·r
                                    : dot(s.normal, normalize(l + s.view));  // n·ĥ
            I.specular += factor * (light.specular * s.specular) *
                          std::pow(std::max(sigma, 0.0f), s.shininess);
        }
    }
    return I;
}

// ---------------------------------------------------------------------------------------------
// Driver.
namespace {

using simd::FloatL;
using simd::kLanes;

// `count` < kLanes floats from p (unaligned); missing lanes read as 0.
FloatL loadLanes(const float* p, int count) {
    alignas(64) float tmp[kLanes] = {};
    std::memcpy(tmp, p, sizeof(float) * size_t(count));
    return simd::load(tmp);
}
void storeLanes(const FloatL& v, float* p, int count) {
    if (!p) return;
    if (count == kLanes) return simd::storeUnaligned(v, p);
    alignas(64) float tmp[kLanes];
    simd::store(v, tmp);
    std::memcpy(p, tmp, sizeof(float) * size_t(count));
}
Vec3T<FloatL> loadVec(const InputChannels& c, int64_t i, int count) {
    return {loadLanes(c.x + i, count), loadLanes(c.y + i, count), loadLanes(c.z + i, count)};
}
// A full pack: plain loads (through loadLanes' stack copy they cost ~5% at 64 lights).
inline Vec3T<FloatL> loadVec(const InputChannels& c, int64_t i) {
    return {simd::loadUnaligned(c.x + i), simd::loadUnaligned(c.y + i),
            simd::loadUnaligned(c.z + i)};
}
void storeVec(const Vec3T<FloatL>& v, const OutputChannels& c, int64_t i, int count) {
    if (!c.r) return;
    storeLanes(v.x, c.r + i, count);
    storeLanes(v.y, c.g + i, count);
    storeLanes(v.z, c.b + i, count);
}

}  // namespace

void shadePoints(const SurfaceArrays& in, int64_t begin, int64_t end, Color3f sceneAmbient,
                 std::span<const PreparedLight> lights, SpecularModel model, LightLoop loop,
                 const ShadeOutputs& out) {
    // The 22 input streams, prefetched 4 packs ahead: the hardware prefetcher alone left ~4% of
    // the time stalled on these loads at 64 lights (perf, 1280×720 G-buffer), more with fewer.
    const float* streams[22] = {
        in.position.x, in.position.y, in.position.z, in.normal.x,   in.normal.y,   in.normal.z,
        in.view.x,     in.view.y,     in.view.z,     in.ambient.x,  in.ambient.y,  in.ambient.z,
        in.diffuse.x,  in.diffuse.y,  in.diffuse.z,  in.specular.x, in.specular.y, in.specular.z,
        in.emission.x, in.emission.y, in.emission.z, in.shininess};
    constexpr int64_t kAhead = 4 * kLanes;
    for (int64_t i = begin; i < end; i += kLanes) {
        const int count = int(std::min<int64_t>(kLanes, end - i));
        if (i + kAhead < end)
            for (const float* p : streams) simd::prefetch(p + i + kAhead);
        const simd::MaskL active =
            count == kLanes ? simd::MaskL(true) : simd::maskFromBits((1u << count) - 1u);
        const SurfaceT<FloatL> s =
            count == kLanes
                ? SurfaceT<FloatL>{loadVec(in.position, i), loadVec(in.normal, i),
                                   loadVec(in.view, i),     loadVec(in.ambient, i),
                                   loadVec(in.diffuse, i),  loadVec(in.specular, i),
                                   loadVec(in.emission, i), simd::loadUnaligned(in.shininess + i)}
                : SurfaceT<FloatL>{
                      loadVec(in.position, i, count), loadVec(in.normal, i, count),
                      loadVec(in.view, i, count),     loadVec(in.ambient, i, count),
                      loadVec(in.diffuse, i, count),  loadVec(in.specular, i, count),
                      loadVec(in.emission, i, count), loadLanes(in.shininess + i, count)};
        const ShadeTerms<FloatL> t = shade(s, sceneAmbient, lights, model, active, loop);
        storeVec(t.total(), out.total, i, count);
        storeVec(t.ambient, out.ambient, i, count);
        storeVec(t.diffuse, out.diffuse, i, count);
        storeVec(t.specular, out.specular, i, count);
        storeVec(t.emission, out.emission, i, count);
    }
}

void shadePointsScalar(const SurfaceArrays& in, int64_t begin, int64_t end, Color3f sceneAmbient,
                       std::span<const PreparedLight> lights, SpecularModel model,
                       const ShadeOutputs& out) {
    const auto get = [](const InputChannels& c, int64_t i) {
        return Vec3f{c.x[i], c.y[i], c.z[i]};
    };
    const auto put = [](const OutputChannels& c, int64_t i, Color3f v) {
        if (c.r) c.r[i] = v.x, c.g[i] = v.y, c.b[i] = v.z;
    };
    for (int64_t i = begin; i < end; ++i) {
        const SurfacePoint p{get(in.position, i), get(in.normal, i),  get(in.view, i),
                             get(in.ambient, i),  get(in.diffuse, i), get(in.specular, i),
                             get(in.emission, i), in.shininess[i]};
        const ScalarTerms t = shadeScalar(p, sceneAmbient, lights, model);
        put(out.total, i, t.total());
        put(out.ambient, i, t.ambient);
        put(out.diffuse, i, t.diffuse);
        put(out.specular, i, t.specular);
        put(out.emission, i, t.emission);
    }
}

}  // namespace lucerna::shading
