// Path tracing (`--method path`): the physically based reference image, an unbiased Monte Carlo
// estimate of the rendering equation
//   L(x, wo) = Le(x, wo) + ∫_Ω f(x, wo, wi)·L(x', −wi)·cos θi dwi
// (J. Kajiya, "The Rendering Equation", SIGGRAPH 1986) by one path per pixel sample, traced from
// the camera. At every vertex the path takes next-event estimation (one light chosen, one point
// on it, one shadow ray) and continues in one direction drawn from the surface's BSDF; light
// that a BSDF-sampled ray finds on an area light or an emissive triangle and the light the
// same light gives by next-event estimation are combined by multiple importance sampling with
// the power heuristic (β = 2; E. Veach, "Robust Monte Carlo Methods for Light Transport
// Simulation", PhD thesis, Stanford 1997, ch. 9; the path-space estimator of ch. 10). Point, spot
// and directional lights are deltas: next-event estimation only. Paths end by Russian roulette
// (J. Arvo, D. Kirk, "Particle Transport and Image Synthesis", SIGGRAPH 1990) from the third
// bounce on, with survival probability min(0.95, max channel of the throughput), or at
// --max-depth bounces.
//
// Lucerna's lecture quantities, read physically:
//   - BRDF: energy-conserving normalised Phong (E. Lafortune, Y. Willems, "Using the Modified
//     Phong Reflectance Model for Physically Based Rendering", 1994),
//       f = mD/π + mS·(h + 2)/(2π)·cos^h α,  α the angle between wi and the mirror direction of wo,
//     whose albedo ∫f cos θ dω is at most max(mD + mS) ≤ 1. Where mD + mS exceeds 1 in some
//     channel both are scaled by 1/max(mD + mS) (energy conservation). Sampled as a mixture:
//     the diffuse lobe (cosine-weighted) with probability max(mD)/(max(mD) + max(mS)), the
//     specular lobe (cos^h α about the mirror direction, cos α = u^(1/(h+1))) otherwise; the pdf
//     in the MIS weights is the mixture pdf. The material's mA and the shading mode are not used
//     (every hit is shaded per point).
//   - Perfect mirror and dielectric lobes: a surface is the mixture mirror (weight kr =
//     reflectivity), dielectric ((1 − kr)·kt, kt = transmission = 1 − opacity × map alpha) and
//     the Phong BRDF ((1 − kr)(1 − kt)); one lobe is chosen with those probabilities, so each
//     carries the path's throughput unchanged. The dielectric reflects with the exact
//     unpolarised Fresnel reflectance (fresnelDielectric) and refracts otherwise (Snell's law);
//     η = 1/ior entering and ior leaving, decided by SurfaceHits::entering (the side the vertex
//     normals point to is outside); total internal reflection reflects. Radiance is not scaled
//     by η² across the interface (camera and lights lie outside the dielectrics, where the
//     factors cancel). Delta lobes take no next-event estimation and no MIS: the next hit's
//     emission counts fully.
//   - Lights: the lecture's light of intensity I and (diffuse) colour C is a physical emitter
//     of π·I·C. Point and spot: radiant intensity π·I·C times the light's own attenuation
//     (shading::referenceAttenuation; inverse-square for a physical light) and cone
//     (shading::referenceSpot). Directional: irradiance π·I·C at normal incidence. Area
//     (rectangle, disk): radiance L = π·I·C / A on its emitting side (both sides when
//     two-sided), sampled uniformly in area (AreaSurface::point) and found by BSDF-sampled rays
//     with AreaSurface::intersect; its attenuation model is not used (the 1/r² comes from the
//     geometry), and it blocks no ray (it is not in the BVH: shadow rays and paths pass through
//     it). So a Lambertian surface lit by a point light reflects f·E·cos = (mD/π)·π·I·C·att·cos
//     = mD·I·C·cos/d², exactly the raster path's diffuse term; a light's specular colour and
//     castsShadows are not used. Emissive triangles (mE > 0, without an emission map) are area
//     lights of radiance mE on their front side (both sides for a double-sided material);
//     those with an emission map are found by BSDF sampling only (MIS weight 1). One light is
//     chosen per vertex with probability proportional to its power: π·max(C)·4π (point, spot),
//     π·max(C)·π·R² (directional; R the radius of the scene's bounds), max(L)·π·A (area,
//     emissive triangle; twice for two-sided).
//   - The ambient terms sA⊗mA and lA have no physical meaning: off in this method. Fog is not
//     simulated. The background colour is a uniform environment radiance for rays that escape
//     (so a plane of albedo ρ under it converges to ρ·background).
//   - The camera: CameraRays' pinhole or thin lens (aperture, focus_distance), the pixel filter
//     by filterOffset (--filter); primary rays carry their differentials (textures filtered as
//     in Whitted's method), the later ones none (the finest level the filter allows).
// Random numbers: every one is PixelSequence(pixel, seed).point2(sample, pair): pair 0 the
// pixel filter, 1 the lens, and for the vertex of bounce d (d = 0 the camera ray's hit) the
// pairs 2 + 4d + {0: lobe choice (x) and Russian roulette (y); 1: the BSDF direction; 2: the
// point on the light; 3: the light choice (x) and the Fresnel or Phong lobe choice (y)}. The
// image is therefore a pure function of (pixel, sample, seed): the same for any thread count,
// any tile order and any split of the samples into calls (4 calls of 16 samples add exactly
// what one call of 64 adds: each sample's radiance goes to the double sum in sample order).
// Parameters: --spp (default 64), --max-depth (the maximum number of bounces, default 6: a path
// has at most max-depth + 1 segments, so a renderer that counts segments, as Embree's
// path-tracer tutorial does with its max_path_length, compares at a length one more; 0 shows
// emitters and the background only, 1 direct light only), --filter, --seed.
// Guard: a sample whose radiance is not finite adds 0 (the sample still counts).
// Cost: per vertex one closest-hit ray, at most one shadow ray and the scalar BSDF and light
// sampling of its lane. Paths go as packets of 16 (rtcIntersect16 / rtcOccluded16, incoherent
// after the camera rays, which go as 4×4 blocks), gathered per 16×16 tile bounce by bounce so
// that only live paths are traced (compaction); 16-ray packets measured 13 % faster than one
// rtcIntersect1 per ray. Hits become surface points through TraceScene::surfaceAt, as in
// Whitted's tracer. No allocation per ray (each thread keeps its queues). Measured
// (docs/techniques/path-tracing.md): the Cornell box at 1280×720, 16 samples: 20.1 M path
// vertices in 3.3 s on 2 threads (6 M/s), as fast as Embree's own path-tracer tutorial on the
// same triangles (ratio 0.99, scripts/embree_peers.sh). The error falls as 1/√spp.
#include "global/path_tracer.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <vector>

#include "global/camera_rays.h"
#include "global/sample_sequence.h"
#include "global/whitted.h"
#include "raytrace/shadow_rays.h"
#include "simd/simd.h"

namespace lucerna::global {

namespace {

constexpr float kInvPi = 1.0f / kPi;

// An orthonormal frame about unit `n` (Duff et al. 2017).
void frameAbout(Vec3f n, Vec3f& t, Vec3f& b) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float c = n.x * n.y * a;
    t = {1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x};
    b = {c, sign + n.y * n.y * a, -n.y};
}

Vec3f aroundAxis(Vec3f axis, float cosA, float phi) {
    Vec3f t, b;
    frameAbout(axis, t, b);
    const float sinA = std::sqrt(std::max(0.0f, 1.0f - cosA * cosA));
    return t * (sinA * std::cos(phi)) + b * (sinA * std::sin(phi)) + axis * cosA;
}

Vec3f mirror(Vec3f wo, Vec3f n) {
    return n * (2.0f * dot(n, wo)) - wo;
}

float powerHeuristic(float a, float b) {
    const float a2 = a * a, b2 = b * b;
    return a2 + b2 > 0 ? a2 / (a2 + b2) : 0.0f;
}

bool finite(Color3f c) {
    return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z);
}

}  // namespace

PhongBrdf PhongBrdf::make(Color3f mD, Color3f mS, float h) {
    PhongBrdf f;
    mD = {std::max(mD.x, 0.0f), std::max(mD.y, 0.0f), std::max(mD.z, 0.0f)};
    mS = {std::max(mS.x, 0.0f), std::max(mS.y, 0.0f), std::max(mS.z, 0.0f)};
    const float sum = maxComponent(mD + mS);
    if (sum > 1.0f) mD = mD * (1.0f / sum), mS = mS * (1.0f / sum);
    f.diffuse = mD, f.specular = mS;
    f.shininess = std::max(h, 0.0f);
    const float d = maxComponent(mD), s = maxComponent(mS);
    f.pDiffuse = d + s > 0 ? d / (d + s) : 1.0f;
    return f;
}

Color3f PhongBrdf::eval(Vec3f n, Vec3f wo, Vec3f wi) const {
    if (!(dot(n, wi) > 0) || !(dot(n, wo) > 0)) return Color3f{0.0f};
    Color3f f = diffuse * kInvPi;
    if (pDiffuse < 1.0f) {
        const float c = dot(mirror(wo, n), wi);
        if (c > 0) f = f + specular * ((shininess + 2.0f) * 0.5f * kInvPi * std::pow(c, shininess));
    }
    return f;
}

float PhongBrdf::pdf(Vec3f n, Vec3f wo, Vec3f wi) const {
    const float cosI = dot(n, wi);
    if (!(cosI > 0) || !(dot(n, wo) > 0)) return 0.0f;
    float p = pDiffuse * cosI * kInvPi;
    if (pDiffuse < 1.0f) {
        const float c = dot(mirror(wo, n), wi);
        if (c > 0)
            p += (1.0f - pDiffuse) * (shininess + 1.0f) * 0.5f * kInvPi * std::pow(c, shininess);
    }
    return p;
}

bool PhongBrdf::sample(Vec3f n, Vec3f wo, Vec2f u, float uLobe, Vec3f& wi) const {
    if (!(dot(n, wo) > 0)) return false;
    const float phi = 2.0f * kPi * u.y;
    if (uLobe < pDiffuse)
        wi = aroundAxis(n, std::sqrt(1.0f - u.x), phi);  // cosine-weighted (Malley)
    else
        wi = aroundAxis(mirror(wo, n), std::pow(1.0f - u.x, 1.0f / (shininess + 1.0f)), phi);
    return dot(n, wi) > 0;
}

float fresnelDielectric(float cosIncident, float n1, float n2) {
    const float ci = std::clamp(cosIncident, 0.0f, 1.0f);
    const float eta = n1 / n2;
    const float sin2t = eta * eta * (1.0f - ci * ci);
    if (sin2t >= 1.0f) return 1.0f;
    const float ct = std::sqrt(1.0f - sin2t);
    const float rs = (n1 * ci - n2 * ct) / (n1 * ci + n2 * ct);
    const float rp = (n1 * ct - n2 * ci) / (n1 * ct + n2 * ci);
    return std::clamp(0.5f * (rs * rs + rp * rp), 0.0f, 1.0f);
}

namespace {

constexpr int kTile = kTracerTile;  // 16 camera packets of 4×4 pixels
constexpr uint32_t kPairsPerVertex = 4;
constexpr int kRouletteBounce = 3;  // Russian roulette from this bounce on

// A light the paths sample: a delta light, an area light or one emissive triangle.
struct Emitter {
    enum class Kind : uint8_t { Delta, Area, Triangle } kind = Kind::Delta;
    bool twoSided = false;
    shading::PreparedLight delta;  // Delta
    shading::AreaSurface area;     // Area
    Vec3f p0{0}, e1{0}, e2{0};     // Triangle: world vertices p0, p0 + e1, p0 + e2
    Vec3f normal{0, 0, 1};         // Triangle: unit front normal
    float areaSize = 0;            // Area, Triangle: A
    Color3f radiance{0.0f};        // Area, Triangle: L; Delta: π·I·C
    float probability = 0;         // of being chosen
};

// Every light of the frame, with the power-proportional choice among them.
struct LightSet {
    std::vector<Emitter> emitters;
    std::vector<float> cdf;            // cumulative probabilities, last = 1
    std::vector<int> areaLights;       // indices of the Area emitters (tested by every ray)
    std::vector<int> objectBase;       // per object: its triangle 0's emitter index, or −1
    std::vector<uint8_t> doubleSided;  // per object: its material emits on both sides

    int choose(float u) const {
        const auto it = std::upper_bound(cdf.begin(), cdf.end(), u);
        return int(std::min<ptrdiff_t>(it - cdf.begin(), ptrdiff_t(cdf.size()) - 1));
    }
};

LightSet buildLights(const TraceScene& ts) {
    LightSet set;
    const Scene& scene = ts.scene();
    std::vector<float> power;
    const Bounds3f bounds = ts.embree().bounds();
    const float radius =
        bounds.empty() ? 1.0f : std::max(0.5f * length(bounds.hi - bounds.lo), 1e-3f);
    for (const Light& light : scene.lights) {
        Emitter e;
        if (std::holds_alternative<AreaLight>(light.shape)) {
            e.kind = Emitter::Kind::Area;
            e.area = shading::areaSurface(light);
            e.areaSize = e.area.area();
            e.twoSided = e.area.twoSided;
            if (!(e.areaSize > 0)) continue;
            e.radiance = light.diffuse * (kPi * light.intensity / e.areaSize);
            power.push_back(maxComponent(e.radiance) * kPi * e.areaSize * (e.twoSided ? 2 : 1));
        } else {
            e.kind = Emitter::Kind::Delta;
            e.delta = shading::prepareLights(std::span<const Light>(&light, 1))[0];
            e.radiance = e.delta.diffuse * kPi;
            const bool directional = e.delta.kind == shading::PreparedLight::Kind::Directional;
            power.push_back(maxComponent(e.radiance) *
                            (directional ? kPi * radius * radius : 4.0f * kPi));
        }
        if (!(power.back() > 0) || !std::isfinite(power.back())) {
            power.pop_back();
            continue;
        }
        set.emitters.push_back(e);
    }
    set.objectBase.assign(scene.objects.size(), -1);
    set.doubleSided.assign(scene.objects.size(), 0);
    for (size_t o = 0; o < scene.objects.size(); ++o) {
        const Object& object = scene.objects[o];
        const Material& m = scene.materials[size_t(object.material)];
        set.doubleSided[o] = m.doubleSided;
        if (!(maxComponent(m.emission) > 0) || m.emissionMap.present()) continue;
        const Mesh& mesh = scene.meshes[size_t(object.mesh)];
        const std::vector<Vec3f>& p = ts.vertices()[o].positions;
        if (mesh.indices.empty() || p.empty()) continue;
        set.objectBase[o] = int(set.emitters.size());
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            Emitter e;
            e.kind = Emitter::Kind::Triangle;
            e.twoSided = m.doubleSided;
            e.p0 = p[mesh.indices[t]];
            e.e1 = p[mesh.indices[t + 1]] - e.p0;
            e.e2 = p[mesh.indices[t + 2]] - e.p0;
            const Vec3f c = cross(e.e1, e.e2);
            const float len = length(c);
            e.areaSize = 0.5f * len;
            e.normal = len > 0 ? c * (1.0f / len) : Vec3f{0, 0, 1};
            e.radiance = m.emission;
            const float w = len > 0 && std::isfinite(len)
                                ? maxComponent(e.radiance) * kPi * e.areaSize * (e.twoSided ? 2 : 1)
                                : 0.0f;
            power.push_back(w);  // zero-area triangles stay in the list, never chosen
            set.emitters.push_back(e);
        }
    }
    double total = 0;
    for (float w : power) total += w;
    set.cdf.resize(power.size());
    double run = 0;
    for (size_t k = 0; k < power.size(); ++k) {
        run += power[k];
        set.emitters[k].probability = total > 0 ? float(power[k] / total) : 0.0f;
        set.cdf[k] = total > 0 ? float(run / total) : 1.0f;
    }
    if (!set.cdf.empty()) set.cdf.back() = 1.0f;
    for (size_t k = 0; k < set.emitters.size(); ++k)
        if (set.emitters[k].kind == Emitter::Kind::Area) set.areaLights.push_back(int(k));
    return set;
}

// AreaSurface::intersect, inline (every ray tests every area light).
inline float intersectArea(const shading::AreaSurface& a, Vec3f origin, Vec3f direction,
                           float tMax) {
    const float dn = dot(direction, a.normal);
    if (!(std::abs(dn) > 1e-12f)) return -1.0f;
    if (!a.twoSided && dn >= 0) return -1.0f;  // the back of a one-sided emitter
    const float t = dot(a.centre - origin, a.normal) / dn;
    if (!(t > 0 && t < tMax)) return -1.0f;
    const Vec3f q = origin + direction * t - a.centre;
    const float u = dot(q, a.u), v = dot(q, a.v);
    const bool inside = a.shape == AreaLight::Shape::Rectangle
                            ? std::abs(u) <= a.halfWidth && std::abs(v) <= a.halfHeight
                            : u * u + v * v <= a.radius * a.radius;
    return inside ? t : -1.0f;
}

// One path between bounces.
struct PathState {
    Vec3f origin, direction;  // direction unit after the camera ray
    Color3f throughput;
    int pixel;   // index within the tile
    int depth;   // bounces so far (0: the camera ray)
    float pdf;   // the BSDF pdf (solid angle) the direction was drawn with
    bool delta;  // drawn by the camera or a delta lobe: emission counts fully
};

// A packet's lanes in arrays (one store per pack instead of one extraction per lane).
struct LaneVec3 {
    alignas(64) float x[simd::kLanes], y[simd::kLanes], z[simd::kLanes];
    void set(const Vec3L& v) { simd::store(v.x, x), simd::store(v.y, y), simd::store(v.z, z); }
    Vec3f operator[](int i) const { return {x[i], y[i], z[i]}; }
};
struct LaneFloat {
    alignas(64) float v[simd::kLanes];
    void set(const FloatL& f) { simd::store(f, v); }
    float operator[](int i) const { return v[i]; }
};
struct UnpackedHits {
    LaneVec3 position, normal, geometric, emission, diffuse, specular;
    LaneFloat distance, shininess, reflectivity, transmission, ior;
    alignas(64) int object[simd::kLanes], triangle[simd::kLanes];
    uint32_t hit = 0, front = 0, entering = 0;

    void set(const SurfaceHits& s, const HitL& h) {
        position.set(s.position), normal.set(s.normal), geometric.set(s.geometric);
        emission.set(s.surface.emission), diffuse.set(s.surface.diffuse);
        specular.set(s.surface.specular);
        distance.set(s.distance), shininess.set(s.surface.shininess);
        reflectivity.set(s.reflectivity), transmission.set(s.transmission), ior.set(s.ior);
        simd::store(s.object, object), simd::store(h.triangle, triangle);
        hit = simd::bitsFromMask(s.hit), front = simd::bitsFromMask(s.front);
        entering = simd::bitsFromMask(s.entering);
    }
};

// The tracer of one thread: its queues live from tile to tile.
class PathTracer {
public:
    PathTracer(const TraceScene& scene, const LightSet& lights, TraceCounters& counters,
               std::vector<PathState>& current, std::vector<PathState>& next)
        : scene_(scene),
          lights_(lights),
          counters_(counters),
          camera_(scene.camera(), scene.settings().width, scene.settings().height),
          current_(current),
          next_(next) {
        const RenderSettings& s = scene.settings();
        maxDepth_ = std::max(0, s.trace.maxDepth);
        filter_ = s.trace.filter;
        seed_ = uint32_t(s.trace.seed);
        background_ = scene.scene().background;
        scale_ = scene.embree().triangleScale();
        diff_ = camera_.differentials();
    }

    // Samples [first, first + count) of the tile at (tx, ty), each added to `acc` as soon as
    // it is complete.
    void traceTile(int tx, int ty, uint32_t first, uint32_t count, Accumulation& acc) {
        const int width = camera_.width, height = camera_.height;
        const int x0 = tx * kTile, y0 = ty * kTile;
        const int x1 = std::min(x0 + kTile, width), y1 = std::min(y0 + kTile, height);
        tileX_ = x0, tileY_ = y0;
        for (uint32_t s = first; s < first + count; ++s) {
            sample_ = s;
            std::fill(std::begin(sum_), std::end(sum_), 0.0f);
            current_.clear();
            for (int by = y0; by < y1; by += 4)
                for (int bx = x0; bx < x1; bx += 4)
                    for (int j = 0; j < 16; ++j) {
                        const int x = bx + (j & 3), y = by + (j >> 2);
                        if (x >= x1 || y >= y1) continue;
                        PathState r;
                        r.pixel = (y - y0) * kTile + (x - x0);
                        r.depth = 0;
                        r.throughput = Color3f{1.0f};
                        r.pdf = 0;
                        r.delta = true;
                        const PixelSequence seq(uint32_t(y * width + x), seed_);
                        const Vec2f offset = filterOffset(filter_, seq.point2(s, 0));
                        const Vec2f lens =
                            camera_.lensRadius > 0 ? seq.point2(s, 1) : Vec2f{0.5f, 0.5f};
                        camera_.ray(float(x) + 0.5f + offset.x, float(y) + 0.5f + offset.y, lens,
                                    r.origin, r.direction);
                        current_.push_back(r);
                    }
            primaryRays_ += int64_t(current_.size());
            bool primary = true;
            while (!current_.empty()) {
                next_.clear();
                for (size_t i = 0; i < current_.size(); i += simd::kLanes)
                    tracePacket(current_.data() + i,
                                int(std::min<size_t>(simd::kLanes, current_.size() - i)), primary);
                current_.swap(next_);
                primary = false;
            }
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) {
                    const float* c = sum_ + 3 * ((y - y0) * kTile + (x - x0));
                    if (!finite(Color3f{c[0], c[1], c[2]})) continue;
                    double* dst = acc.sum.data() + 3 * (size_t(y) * size_t(width) + size_t(x));
                    dst[0] += double(c[0]), dst[1] += double(c[1]), dst[2] += double(c[2]);
                }
        }
        // The tile's counts, once (an atomic per packet costs more than it counts).
        counters_.add(counters_.primary, primaryRays_);
        counters_.add(counters_.pathVertices, pathVertices_);
        counters_.add(counters_.shadow, shadowRays_);
        primaryRays_ = pathVertices_ = shadowRays_ = 0;
    }

private:
    void add(int pixel, Color3f c) {
        float* p = sum_ + 3 * pixel;
        p[0] += c.x, p[1] += c.y, p[2] += c.z;
    }
    uint32_t imagePixel(int tilePixel) const {
        return uint32_t((tileY_ + tilePixel / kTile) * camera_.width + tileX_ + tilePixel % kTile);
    }

    void tracePacket(const PathState* paths, int n, bool primary) {
        constexpr int L = simd::kLanes;
        MaskL active;
        const RayL ray =
            queuedRays(paths, n, primary ? camera_.zNear : 0.0f,
                       primary ? camera_.zFar : std::numeric_limits<float>::infinity(), active);
        const HitL hits = scene_.embree().intersect(ray, active, primary);
        UnpackedHits& s = unpacked_;
        s.set(scene_.surfaceAt(ray, hits, active, primary ? &diff_ : nullptr), hits);
        const uint32_t hitBits = s.hit;

        // Next-event estimation's shadow rays, one per lane at most.
        alignas(64) float ox[L], oy[L], oz[L], dx[L], dy[L], dz[L], tn[L], tf[L];
        Color3f pending[L];
        int pendingPixel[L];
        uint32_t shadowBits = 0;
        int vertices = 0;

        for (int i = 0; i < n; ++i) {
            const PathState& path = paths[i];
            const Vec3f d = path.depth == 0 ? normalize(path.direction) : path.direction;
            const bool hit = (hitBits >> i) & 1u;
            const float tHit = hit ? s.distance[i] : std::numeric_limits<float>::infinity();

            // Area lights crossed before the hit (they are not in the BVH).
            for (int k : lights_.areaLights) {
                const Emitter& e = lights_.emitters[size_t(k)];
                const float t = intersectArea(e.area, path.origin, d, tHit);
                if (!(t > 0)) continue;
                float w = 1.0f;
                if (!path.delta) {
                    const float cosL = std::abs(dot(e.area.normal, d));
                    w = powerHeuristic(path.pdf, e.probability * t * t / (e.areaSize * cosL));
                }
                add(path.pixel, path.throughput * e.radiance * w);
            }
            if (!hit) {
                add(path.pixel, path.throughput * background_);
                continue;
            }
            ++vertices;
            const int object = s.object[i];
            const Vec3f ng = s.geometric[i];

            // Emission of the surface hit.
            const Color3f mE = s.emission[i];
            if (maxComponent(mE) > 0 &&
                (((s.front >> i) & 1u) || lights_.doubleSided[size_t(object)])) {
                float w = 1.0f;
                const int base = lights_.objectBase[size_t(object)];
                if (!path.delta && base >= 0) {
                    const Emitter& e = lights_.emitters[size_t(base + s.triangle[i])];
                    const float cosL = std::abs(dot(ng, d));
                    w = powerHeuristic(path.pdf, e.probability * tHit * tHit / (e.areaSize * cosL));
                }
                add(path.pixel, path.throughput * mE * w);
            }
            if (path.depth >= maxDepth_) continue;

            const Vec3f p = s.position[i];
            Vec3f nrm = s.normal[i];
            if (dot(nrm, d) >= 0) nrm = ng;  // an interpolated normal turned away from the ray
            const float offset = raytrace::offsetDistance(p, scale_);
            const Vec3f above = p + ng * offset, below = p - ng * offset;
            const PixelSequence seq(imagePixel(path.pixel), seed_);
            const uint32_t pair = 2 + uint32_t(path.depth) * kPairsPerVertex;
            // The vertex's points, drawn only where they are used (the image does not change).
            Vec2f uLobe{1.0f, 0.0f}, uChoice{0.0f, 0.0f};
            bool haveLobe = false, haveChoice = false;
            const auto lobe = [&]() {
                if (!haveLobe) uLobe = seq.point2(sample_, pair), haveLobe = true;
                return uLobe;
            };
            const auto choice = [&]() {
                if (!haveChoice) uChoice = seq.point2(sample_, pair + 3), haveChoice = true;
                return uChoice;
            };

            PathState child = path;
            child.depth = path.depth + 1;
            const float kr = std::clamp(s.reflectivity[i], 0.0f, 1.0f);
            const float kt = std::clamp(s.transmission[i], 0.0f, 1.0f) * (1.0f - kr);
            if (kr + kt > 0 && lobe().x < kr + kt) {
                // A delta lobe: the mirror, or the dielectric's reflection or refraction.
                bool reflect = uLobe.x < kr;
                Vec3f dir = d - nrm * (2.0f * dot(d, nrm));
                if (!reflect) {
                    const float ior = s.ior[i];
                    const bool entering = ((s.entering >> i) & 1u);
                    const float n1 = entering ? 1.0f : ior, n2 = entering ? ior : 1.0f;
                    const float F = fresnelDielectric(-dot(d, nrm), n1, n2);
                    Vec3f t;
                    if (choice().y < F || !refractDirection(d, nrm, n1 / n2, t))
                        reflect = true;
                    else
                        dir = t;
                }
                if (reflect ? !(dot(dir, ng) > 0) : !(dot(dir, ng) < 0)) continue;
                child.origin = reflect ? above : below;
                child.direction = dir;
                child.delta = true;
                child.pdf = 0;
            } else {
                // The Phong BRDF: next-event estimation, then a direction from the BRDF.
                const PhongBrdf brdf = PhongBrdf::make(s.diffuse[i], s.specular[i], s.shininess[i]);
                if (brdf.black()) continue;
                const Vec3f wo = -d;
                if (!lights_.emitters.empty()) {
                    const Emitter& e = lights_.emitters[size_t(
                        lights_.emitters.size() > 1 ? lights_.choose(choice().x) : 0)];
                    Color3f c{0.0f};
                    raytrace::Ray sr;
                    if (sampleLight(e, seq.point2(sample_, pair + 2), p, ng, nrm, wo, brdf, c,
                                    sr)) {
                        c = path.throughput * c;
                        if (maxComponent(c) > 0 && finite(c)) {
                            if (sr.tfar > sr.tnear) {
                                ox[i] = sr.origin.x, oy[i] = sr.origin.y, oz[i] = sr.origin.z;
                                dx[i] = sr.direction.x, dy[i] = sr.direction.y,
                                dz[i] = sr.direction.z;
                                tn[i] = sr.tnear, tf[i] = sr.tfar;
                                pending[i] = c;
                                pendingPixel[i] = path.pixel;
                                shadowBits |= 1u << i;
                            } else {
                                add(path.pixel, c);
                            }
                        }
                    }
                }
                Vec3f wi;
                if (!brdf.sample(nrm, wo, seq.point2(sample_, pair + 1),
                                 brdf.pDiffuse < 1 ? choice().y : 0.0f, wi))
                    continue;
                if (!(dot(wi, ng) > 0)) continue;
                const float pdf = brdf.pdf(nrm, wo, wi);
                if (!(pdf > 0)) continue;
                child.throughput = path.throughput * brdf.eval(nrm, wo, wi) * (dot(nrm, wi) / pdf);
                child.origin = above;
                child.direction = wi;
                child.delta = false;
                child.pdf = pdf;
            }
            // Russian roulette.
            if (child.depth >= kRouletteBounce) {
                const float q = std::min(0.95f, maxComponent(child.throughput));
                if (!(lobe().y < q)) continue;
                child.throughput = child.throughput * (1.0f / q);
            }
            if (!(maxComponent(child.throughput) > 0) || !finite(child.throughput)) continue;
            next_.push_back(child);
        }
        pathVertices_ += vertices;

        if (shadowBits) {
            const auto lanes = [&](const float* a, float fill) {
                return FloatL([&](auto j) { return (shadowBits >> int(j)) & 1u ? a[j] : fill; });
            };
            RayL sray;
            sray.origin = {lanes(ox, 0), lanes(oy, 0), lanes(oz, 0)};
            sray.direction = {lanes(dx, 0), lanes(dy, 0), lanes(dz, 1)};
            sray.tnear = lanes(tn, 0);
            sray.tfar = lanes(tf, 1);
            const MaskL want = simd::maskFromBits(shadowBits);
            const uint32_t blocked =
                simd::bitsFromMask(scene_.embree().occluded(sray, want, false));
            shadowRays_ += std::popcount(shadowBits);
            for (int i = 0; i < n; ++i)
                if (((shadowBits >> i) & 1u) && !((blocked >> i) & 1u))
                    add(pendingPixel[i], pending[i]);
        }
    }

    // Next-event estimation towards emitter e: the unshadowed contribution f·Le·cos/pdf (with
    // its MIS weight, divided by the choice's probability) into `c`, and the shadow ray.
    bool sampleLight(const Emitter& e, Vec2f u, Vec3f p, Vec3f ng, Vec3f n, Vec3f wo,
                     const PhongBrdf& brdf, Color3f& c, raytrace::Ray& sr) const {
        const shading::Vec3T<float> pp = shading::broadcast<float>(p),
                                    nn = shading::broadcast<float>(ng);
        if (e.kind == Emitter::Kind::Delta) {
            const shading::PreparedLight& l = e.delta;
            Vec3f wi;
            float att = 1.0f;
            if (l.kind == shading::PreparedLight::Kind::Directional) {
                wi = l.position;
            } else {
                const Vec3f to = l.position - p;
                const float dist = length(to);
                if (!(dist > 0)) return false;
                wi = to * (1.0f / dist);
                att = shading::referenceAttenuation(l, dist) * shading::referenceSpot(l, wi);
            }
            const float cosI = dot(n, wi);
            if (!(cosI > 0) || !(dot(ng, wi) > 0) || !(att > 0)) return false;
            c = brdf.eval(n, wo, wi) * e.radiance * (att * cosI / e.probability);
            sr = raytrace::shadowRay(pp, nn, l, scale_);
            return true;
        }
        Vec3f x, emitterNormal;
        if (e.kind == Emitter::Kind::Area) {
            x = e.area.point(u);
            emitterNormal = e.area.normal;
        } else {
            const float su = std::sqrt(u.x);
            x = e.p0 + e.e1 * (su * (1.0f - u.y)) + e.e2 * (su * u.y);
            emitterNormal = e.normal;
        }
        const Vec3f to = x - p;
        const float d2 = dot(to, to);
        if (!(d2 > 0)) return false;
        const Vec3f wi = to * (1.0f / std::sqrt(d2));
        float cosL = -dot(emitterNormal, wi);
        if (e.twoSided) cosL = std::abs(cosL);
        const float cosI = dot(n, wi);
        if (!(cosL > 0) || !(cosI > 0) || !(dot(ng, wi) > 0)) return false;
        const float pdfLight = e.probability * d2 / (e.areaSize * cosL);  // solid angle
        const float w = powerHeuristic(pdfLight, brdf.pdf(n, wo, wi));
        c = brdf.eval(n, wo, wi) * e.radiance * (w * cosI / pdfLight);
        sr = raytrace::shadowRayToArea(pp, nn, shading::broadcast<float>(x), emitterNormal, scale_);
        return true;
    }

    const TraceScene& scene_;
    const LightSet& lights_;
    TraceCounters& counters_;
    CameraRays camera_;
    std::vector<PathState>& current_;
    std::vector<PathState>& next_;
    RayDifferentialsL diff_;
    int maxDepth_ = 6;
    PixelFilter filter_ = PixelFilter::Box;
    uint32_t seed_ = 0;
    uint32_t sample_ = 0;
    float scale_ = 0;
    Color3f background_{0.0f};
    float sum_[kTile * kTile * 3] = {};
    UnpackedHits unpacked_;
    int tileX_ = 0, tileY_ = 0;
    int64_t primaryRays_ = 0, pathVertices_ = 0, shadowRays_ = 0;  // this tile's, so far
};

}  // namespace

void tracePaths(const TraceScene& scene, uint32_t first, uint32_t count, Accumulation& acc,
                const ThreadPool& pool, TraceCounters& counters) {
    const int width = scene.settings().width, height = scene.settings().height;
    const int tilesX = (width + kTile - 1) / kTile, tilesY = (height + kTile - 1) / kTile;
    const LightSet lights = buildLights(scene);
    pool.parallelFor(int64_t(tilesX) * tilesY, 1, [&](int64_t begin, int64_t end) {
        simd::FlushDenormals ftz;
        thread_local std::vector<PathState> current, next;
        PathTracer tracer(scene, lights, counters, current, next);
        for (int64_t t = begin; t < end; ++t)
            tracer.traceTile(int(t % tilesX), int(t / tilesX), first, count, acc);
    });
    acc.samples += count;
}

}  // namespace lucerna::global
