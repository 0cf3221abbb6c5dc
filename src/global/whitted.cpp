#include "global/whitted.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "global/camera_rays.h"
#include "global/distributed.h"
#include "global/sample_sequence.h"
#include "raytrace/shadow_rays.h"
#include "simd/simd.h"

namespace lucerna::global {

float schlickReflectance(float cosIncident, float n1, float n2) {
    float c = std::clamp(cosIncident, 0.0f, 1.0f);
    if (n1 > n2) {  // leaving the denser medium: Schlick with the transmitted angle
        const float eta = n1 / n2;
        const float sin2 = eta * eta * (1.0f - c * c);
        if (sin2 >= 1.0f) return 1.0f;
        c = std::sqrt(1.0f - sin2);
    }
    const float r0 = (n1 - n2) / (n1 + n2);
    const float f0 = r0 * r0;
    const float m = 1.0f - c;
    return f0 + (1.0f - f0) * m * m * m * m * m;
}

bool refractDirection(Vec3f d, Vec3f n, float eta, Vec3f& out) {
    const float c = -dot(d, n);
    const float k = 1.0f - eta * eta * (1.0f - c * c);
    if (k < 0) return false;
    out = normalize(d * eta + n * (eta * c - std::sqrt(k)));
    return true;
}

namespace {

constexpr int kTile = kTracerTile;  // 16 primary packets of 4×4 pixels

// A ray waiting in a tile's queue: what it carries to the pixel.
struct PendingRay {
    Vec3f origin, direction;
    Color3f weight;
    int pixel;
    uint32_t sample;
    int depth;
    Vec3f dOdx, dOdy, dDdx, dDdy;
};

Vec3f laneOf(const Vec3L& v, int i) {
    return {v.x[i], v.y[i], v.z[i]};
}

// The tracer of one thread: its queues live from tile to tile.
class Tracer {
public:
    Tracer(const TraceScene& scene, bool distributed, TraceCounters& counters,
           std::vector<PendingRay>& current, std::vector<PendingRay>& next)
        : scene_(scene),
          distributed_(distributed),
          counters_(counters),
          camera_(scene.camera(), scene.settings().width, scene.settings().height),
          current_(current),
          next_(next) {
        const RenderSettings& s = scene.settings();
        maxDepth_ = s.trace.maxDepth;
        cutoff_ = s.trace.cutoff;
        fresnel_ = s.trace.fresnel;
        filter_ = s.trace.filter;
        seed_ = uint32_t(s.trace.seed);
        centre_ = !distributed && s.trace.samples(s.method) == 1;
        if (distributed) {
            pointLights_ = pointLikeLights(scene.lights(), scene.scene());
            areas_ = areaLights(scene.scene());
        }
        background_ = scene.scene().background;
        fogColour_ = scene.context().fog.color;
    }

    // Samples [first, first + count) of the tile at (tx, ty), each added to `acc` once it is
    // complete (in sample order, so a split of the samples into calls adds the same sums).
    void traceTile(int tx, int ty, uint32_t first, uint32_t count, Accumulation& acc) {
        const int width = camera_.width, height = camera_.height;
        const int x0 = tx * kTile, y0 = ty * kTile;
        tileX_ = x0, tileY_ = y0;
        const RayDifferentialsL diff = camera_.differentials();
        for (uint32_t s = first; s < first + count; ++s) {
            std::fill(std::begin(sum_), std::end(sum_), 0.0f);
            for (int by = y0; by < std::min(y0 + kTile, height); by += 4)
                for (int bx = x0; bx < std::min(x0 + kTile, width); bx += 4) {
                    PendingRay rays[simd::kLanes];
                    int n = 0;
                    for (int j = 0; j < 16; ++j) {
                        const int x = bx + (j & 3), y = by + (j >> 2);
                        if (x >= width || y >= height) continue;
                        PendingRay& r = rays[n++];
                        r.pixel = y * width + x;
                        r.sample = s;
                        r.depth = 0;
                        r.weight = Color3f{1.0f};
                        Vec2f offset{0, 0}, lens{0.5f, 0.5f};
                        if (!centre_) {
                            const PixelSequence seq(uint32_t(r.pixel), seed_);
                            offset = filterOffset(filter_, seq.point2(s, 0));
                            if (distributed_) lens = seq.point2(s, 1);
                        }
                        camera_.ray(float(x) + 0.5f + offset.x, float(y) + 0.5f + offset.y, lens,
                                    r.origin, r.direction);
                        r.dOdx = laneOf(diff.dOdx, 0), r.dOdy = laneOf(diff.dOdy, 0);
                        r.dDdx = laneOf(diff.dDdx, 0), r.dDdy = laneOf(diff.dDdy, 0);
                    }
                    tracePacket(rays, n, true);
                }
            // The secondary rays, generation by generation, 16 at a time.
            while (!next_.empty()) {
                current_.swap(next_);
                next_.clear();
                for (size_t i = 0; i < current_.size(); i += simd::kLanes)
                    tracePacket(current_.data() + i,
                                int(std::min<size_t>(simd::kLanes, current_.size() - i)), false);
            }
            for (int y = y0; y < std::min(height, y0 + kTile); ++y)
                for (int x = x0; x < std::min(width, x0 + kTile); ++x) {
                    const float* src = sum_ + 3 * size_t((y - y0) * kTile + (x - x0));
                    double* dst = acc.sum.data() + 3 * (size_t(y) * size_t(width) + size_t(x));
                    dst[0] += src[0], dst[1] += src[1], dst[2] += src[2];
                }
        }
        // The tile's counts, once (an atomic per packet and light cost more than the rays).
        counters_.add(counters_.primary, primaryRays_);
        counters_.add(counters_.secondary, secondaryRays_);
        counters_.add(counters_.shadow, shadowRays_);
        primaryRays_ = secondaryRays_ = shadowRays_ = 0;
    }

private:
    void add(int pixel, Vec3f c) {
        const int x = pixel % camera_.width - tileX_, y = pixel / camera_.width - tileY_;
        float* p = sum_ + 3 * size_t(y * kTile + x);
        p[0] += c.x, p[1] += c.y, p[2] += c.z;
    }

    void push(const PendingRay& parent, Vec3f origin, Vec3f direction, Color3f weight,
              const Vec3f dP[2], const Vec3f dD[2]) {
        if (!(maxComponent(weight) > cutoff_) || parent.depth >= maxDepth_) return;
        PendingRay r;
        r.origin = origin, r.direction = direction, r.weight = weight;
        r.pixel = parent.pixel, r.sample = parent.sample, r.depth = parent.depth + 1;
        r.dOdx = dP[0], r.dOdy = dP[1], r.dDdx = dD[0], r.dDdy = dD[1];
        next_.push_back(r);
    }

    void tracePacket(const PendingRay* rays, int n, bool primary) {
        MaskL active;
        const RayL ray =
            queuedRays(rays, n, primary ? camera_.zNear : 0.0f,
                       primary ? camera_.zFar : std::numeric_limits<float>::infinity(), active);
        const RayDifferentialsL diff{
            gatherLanes(rays, n, &PendingRay::dOdx), gatherLanes(rays, n, &PendingRay::dOdy),
            gatherLanes(rays, n, &PendingRay::dDdx), gatherLanes(rays, n, &PendingRay::dDdy)};
        const HitL hits = scene_.embree().intersect(ray, active, primary);
        (primary ? primaryRays_ : secondaryRays_) += n;
        const SurfaceHits s = scene_.surfaceAt(ray, hits, active, &diff);

        // The local model at the hits (distributed: the area lights sampled per lane).
        Vec3L local{FloatL(0.0f), FloatL(0.0f), FloatL(0.0f)};
        FloatL fog(1.0f);
        if (simd::any(s.hit)) {
            if (distributed_) {
                local = scene_.localColour(s, pointLights_, shadowRays_);
                if (!areas_.empty() && scene_.settings().shading == ShadingMode::Phong) {
                    int pixel[simd::kLanes];
                    uint32_t sample[simd::kLanes];
                    for (int i = 0; i < simd::kLanes; ++i)
                        pixel[i] = i < n ? rays[i].pixel : 0,
                        sample[i] = i < n ? rays[i].sample : 0;
                    local = local + sampledAreaLight(scene_, areas_, s, pixel, sample,
                                                     pairBase(rays[0].depth), shadowRays_);
                }
            } else {
                local = scene_.localColour(s, shadowRays_);
            }
            if (scene_.fogged()) {
                fog = scene_.fogFactor(s, primary);
                if (scene_.context().clampBeforeFog)
                    local = {simd::clamp01(local.x), simd::clamp01(local.y),
                             simd::clamp01(local.z)};
            }
        }

        const uint32_t hitBits = simd::bitsFromMask(s.hit);
        for (int i = 0; i < n; ++i) {
            const PendingRay& r = rays[i];
            if (!((hitBits >> i) & 1u)) {
                add(r.pixel, r.weight * background_);
                continue;
            }
            const float f = fog[i];
            add(r.pixel, r.weight * (laneOf(local, i) * f + fogColour_ * (1.0f - f)));
            const float kr = s.reflectivity[i], kt = s.transmission[i];
            if (kr <= 0 && kt <= 0) continue;
            spawnChildren(r, s, i, r.weight * f, kr, kt);
        }
    }

    // The dimension pairs of a bounce: the area lights, then the reflection and refraction lobes.
    uint32_t pairBase(int depth) const { return 2 + uint32_t(depth) * uint32_t(areas_.size() + 2); }

    void spawnChildren(const PendingRay& r, const SurfaceHits& s, int i, Color3f w, float kr,
                       float kt) {
        const Vec3f d = normalize(r.direction);
        const float invLen = 1.0f / length(r.direction);
        // Differentials of the unit direction: (dD − d (d·dD)) / |D|.
        const auto unitDiff = [&](Vec3f dD) { return (dD - d * dot(d, dD)) * invLen; };
        const Vec3f dd[2] = {unitDiff(r.dDdx), unitDiff(r.dDdy)};
        const Vec3f dP[2] = {laneOf(s.dPdx, i), laneOf(s.dPdy, i)};
        const Vec3f p = laneOf(s.position, i), ng = laneOf(s.geometric, i);
        Vec3f n = laneOf(s.normal, i);
        if (dot(n, d) >= 0) n = ng;  // an interpolated normal turned away from the ray
        const float offset = raytrace::offsetDistance(p, scene_.embree().triangleScale());
        const Vec3f above = p + ng * offset, below = p - ng * offset;
        const float shininess = s.surface.shininess[i];
        const PixelSequence seq(uint32_t(r.pixel), seed_);
        const uint32_t pair = pairBase(r.depth) + uint32_t(areas_.size());

        // Refraction: η by the side (the vertex normals point outside).
        float reflected = kr, transmitted = kt;
        Vec3f t{0, 0, 0};
        float eta = 1.0f;
        if (kt > 0) {
            const float ior = s.ior[i];
            const bool entering = s.entering[i];
            const float n1 = entering ? 1.0f : ior, n2 = entering ? ior : 1.0f;
            eta = n1 / n2;
            if (!refractDirection(d, n, eta, t)) {
                reflected += transmitted;  // total internal reflection
                transmitted = 0;
            } else if (fresnel_) {
                const float F = schlickReflectance(-dot(d, n), n1, n2);
                reflected += transmitted * F;
                transmitted *= 1.0f - F;
            }
        }
        if (reflected > 0) {
            Vec3f dir = d - n * (2.0f * dot(d, n));
            if (distributed_) dir = sampleLobe(dir, shininess, seq.point2(r.sample, pair));
            if (dot(dir, ng) > 0) {
                // Igehy's reflected differentials with the normal's derivative taken as 0.
                const Vec3f dD[2] = {dd[0] - n * (2.0f * dot(dd[0], n)),
                                     dd[1] - n * (2.0f * dot(dd[1], n))};
                push(r, above, dir, w * reflected, dP, dD);
            }
        }
        if (transmitted > 0) {
            Vec3f dir = t;
            if (distributed_) dir = sampleLobe(dir, shininess, seq.point2(r.sample, pair + 1));
            if (dot(dir, ng) < 0) {
                // Igehy's refracted differentials, t = η d − μ n with
                // ∂μ = (η − η²(d·n)/(t·n))·∂(d·n), the normal's derivative taken as 0.
                const float tn = dot(t, n);
                const float dmuScale = eta - (tn != 0 ? eta * eta * dot(d, n) / tn : 0.0f);
                const Vec3f dD[2] = {dd[0] * eta - n * (dmuScale * dot(dd[0], n)),
                                     dd[1] * eta - n * (dmuScale * dot(dd[1], n))};
                push(r, below, dir, w * transmitted, dP, dD);
            }
        }
    }

    const TraceScene& scene_;
    bool distributed_;
    TraceCounters& counters_;
    CameraRays camera_;
    int maxDepth_ = 6;
    float cutoff_ = 1e-3f;
    bool fresnel_ = false;
    PixelFilter filter_ = PixelFilter::Box;
    uint32_t seed_ = 0;
    bool centre_ = true;
    Color3f background_{0.0f}, fogColour_{0.0f};
    std::vector<shading::PreparedLight> pointLights_;
    std::vector<SampledArea> areas_;
    std::vector<PendingRay>& current_;  // the thread's queues, kept between frames
    std::vector<PendingRay>& next_;
    float sum_[kTile * kTile * 3] = {};  // the sample's radiance per pixel of the tile
    int64_t primaryRays_ = 0, secondaryRays_ = 0, shadowRays_ = 0;  // this tile's, so far
    int tileX_ = 0, tileY_ = 0;
};

}  // namespace

void traceRecursive(const TraceScene& scene, bool distributed, uint32_t first, uint32_t count,
                    Accumulation& acc, const ThreadPool& pool, TraceCounters& counters) {
    const int width = scene.settings().width, height = scene.settings().height;
    const int tilesX = (width + kTile - 1) / kTile, tilesY = (height + kTile - 1) / kTile;
    pool.parallelFor(int64_t(tilesX) * tilesY, 1, [&](int64_t begin, int64_t end) {
        simd::FlushDenormals ftz;
        thread_local std::vector<PendingRay> current, next;
        Tracer tracer(scene, distributed, counters, current, next);
        for (int64_t t = begin; t < end; ++t)
            tracer.traceTile(int(t % tilesX), int(t / tilesX), first, count, acc);
    });
    acc.samples += count;
}

}  // namespace lucerna::global
