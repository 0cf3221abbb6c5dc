// Screen-space shadows: the camera pass that every screen technique starts from (the technique
// contract is in screen_shadows.h).
#include "shadows/screen_shadows.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/task_arena.h>

#include "core/error.h"
#include "core/timer.h"
#include "raster/block.h"

namespace lucerna::shadows {

bool beginMask(const char* technique, const ScreenInputs& frame, int source, std::span<float> out) {
    if (out.size() != frame.samples.pixelCount())
        fail("{}: mask has {} values for {} pixels", technique, out.size(),
             frame.samples.pixelCount());
    if (source < 0 || size_t(source) >= frame.scene.lights.size())
        fail("{}: light {} does not exist ({} lights)", technique, source,
             frame.scene.lights.size());
    std::fill(out.begin(), out.end(), 1.0f);
    return !out.empty();
}

size_t CameraSamples::memoryBytes() const {
    return position.capacity() * sizeof(Vec3f) + normal.capacity() * sizeof(Vec3f) +
           depth.capacity() * sizeof(float) + covered.capacity() * sizeof(uint8_t);
}

namespace {

// The camera pass's fragment program: writes the visible fragment's sample straight into the
// row-major arrays. A tile belongs to one thread and its triangles arrive in submission order,
// so the last fragment that passes the depth test at a pixel is the one left there.
struct CameraSampleProgram {
    static constexpr bool kShades = true;
    std::span<const std::vector<Vec3f>> positions;       // per drawId
    std::span<const std::span<const uint32_t>> indices;  // per drawId
    CameraSamples* out;

    void shade(const raster::Fragments& f, raster::ColorL& color) const {
        color = {FloatL(0.0f), FloatL(0.0f), FloatL(0.0f), FloatL(0.0f)};
        const uint32_t id = f.triangle->drawId;
        const uint32_t* idx = indices[id].data() + 3 * size_t(f.triangle->primitiveId);
        const std::vector<Vec3f>& world = positions[id];
        const Vec3f a = world[idx[0]], b = world[idx[1]], c = world[idx[2]];
        // pipelines::interpolate's arithmetic, lane by lane.
        const FloatL px = f.b0 * a.x + f.b1 * b.x + f.b2 * c.x;
        const FloatL py = f.b0 * a.y + f.b1 * b.y + f.b2 * c.y;
        const FloatL pz = f.b0 * a.z + f.b1 * b.z + f.b2 * c.z;
        Vec3f n = cross(b - a, c - a);
        const float len = length(n);
        n = len > 0.0f ? n * (1.0f / len) : Vec3f{0, 0, 0};
        if (!f.frontFacing) n = n * -1.0f;
        const int width = out->width;
        for (int lane = 0; lane < simd::kLanes; ++lane) {
            if (!f.active[lane]) continue;
            const size_t pixel = size_t(f.y + raster::laneY(lane)) * size_t(width) +
                                 size_t(f.x + raster::laneX(lane));
            out->position[pixel] = {px[lane], py[lane], pz[lane]};
            out->normal[pixel] = n;
            out->depth[pixel] = f.depth[lane];
            out->covered[pixel] = 1;
        }
    }
};

}  // namespace

void renderCameraSamples(const ThreadPool& pool, raster::Rasterizer& rasterizer,
                         std::span<const raster::DrawCall> opaque,
                         std::span<const std::vector<Vec3f>> worldPositions,
                         raster::Framebuffer& target, CameraSamples& out) {
    // Per drawId: the draw's indices, and a check that its world positions are there.
    std::vector<std::span<const uint32_t>> indices;
    for (const raster::DrawCall& d : opaque) {
        if (d.drawId >= worldPositions.size())
            fail("camera samples: draw {} has no world positions ({} given)", d.drawId,
                 worldPositions.size());
        if (d.vertices && worldPositions[d.drawId].size() != d.vertices->size())
            fail("camera samples: draw {} has {} world positions for {} vertices", d.drawId,
                 worldPositions[d.drawId].size(), d.vertices->size());
        if (indices.size() <= d.drawId) indices.resize(size_t(d.drawId) + 1);
        indices[d.drawId] = d.indices;
    }
    out.width = target.width();
    out.height = target.height();
    const size_t n = out.pixelCount();
    out.position.assign(n, Vec3f{0, 0, 0});
    out.normal.assign(n, Vec3f{0, 0, 0});
    out.depth.assign(n, 1.0f);
    out.covered.assign(n, 0);
    target.clear(pool, {0, 0, 0, 0});
    if (opaque.empty()) return;
    raster::PassState state;
    state.colorWrite = false;
    rasterizer.draw(pool, opaque, state, CameraSampleProgram{worldPositions, indices, &out},
                    target);
}

shading::PreparedLight hardShadowLight(const Light& light) {
    if (const auto* a = std::get_if<AreaLight>(&light.shape)) {
        Light centre = light;
        centre.shape = PointLight{a->position};
        return shading::prepareLights(std::span<const Light>(&centre, 1)).front();
    }
    return shading::prepareLights(std::span<const Light>(&light, 1)).front();
}

double ScreenShadows::build(const ScreenInputs& frame, ScreenTechnique& technique,
                            const ShadowOptions& options) {
    Timer timer;
    scene_ = &frame.scene;
    samples_ = &frame.samples;
    pool_ = &frame.pool;
    options_ = options;
    fallback_.reset();
    fallbackReady_ = false;
    fallbackLanes_ = 0;
    const Scene& scene = frame.scene;
    const Bounds3f bounds = scene.bounds();
    float size = 1.0f;
    if (!bounds.empty()) {
        size = maxComponent(bounds.extent());
        for (int i = 0; i < 3; ++i)
            size = std::max({size, std::abs(bounds.lo[i]), std::abs(bounds.hi[i])});
    }
    tolerance_ = kMatchRelative * size;
    casts_.assign(scene.lights.size(), 0);
    maskIndex_.assign(scene.lights.size(), -1);
    hardLights_.assign(scene.lights.size(), shading::PreparedLight{});
    size_t used = 0;
    for (size_t li = 0; li < scene.lights.size(); ++li) {
        const Light& light = scene.lights[li];
        if (!light.castsShadows || int(used) >= options.maxLights) continue;
        hardLights_[li] = hardShadowLight(light);
        hardLights_[li].source = int(li);
        if (masks_.size() <= used) masks_.emplace_back();
        masks_[used].resize(frame.samples.pixelCount());
        technique.computeMask(frame, int(li), masks_[used]);
        maskIndex_[li] = int(used);
        casts_[li] = 1;
        ++used;
    }
    masks_.resize(used);
    return timer.elapsedMs();
}

const std::vector<float>* ScreenShadows::maskOf(int source) const {
    if (source < 0 || size_t(source) >= maskIndex_.size() || maskIndex_[size_t(source)] < 0)
        return nullptr;
    return &masks_[size_t(maskIndex_[size_t(source)])];
}

FloatL ScreenShadows::visibility(const Vec3L& p, const Vec3L& ng,
                                 const shading::PreparedLight& light, const MaskL& active,
                                 const IntL& pixel) const {
    const std::vector<float>* mask = maskOf(light.source);
    if (!mask) return FloatL(1.0f);
    const CameraSamples& cs = *samples_;
    const int64_t n = int64_t(cs.pixelCount());
    FloatL v(1.0f);
    MaskL other(false);
    for (int lane = 0; lane < simd::kLanes; ++lane) {
        if (!active[lane]) continue;
        const int64_t px = pixel[lane];
        bool match = px >= 0 && px < n && cs.covered[size_t(px)];
        if (match) {
            const Vec3f s = cs.position[size_t(px)];
            match = std::abs(p.x[lane] - s.x) <= tolerance_ &&
                    std::abs(p.y[lane] - s.y) <= tolerance_ &&
                    std::abs(p.z[lane] - s.z) <= tolerance_;
        }
        if (match)
            v[lane] = (*mask)[size_t(px)];
        else
            other[lane] = true;
    }
    if (simd::none(other)) return v;
    fallbackLanes_.fetch_add(simd::popcount(other), std::memory_order_relaxed);
    if (!fallbackReady_.load(std::memory_order_acquire)) {
        // Built on first use, once: the other threads wait. Isolated, so this thread does not
        // pick up another pack of the same frame (which would wait for itself) while the BVH
        // build runs its own parallel loops.
        std::lock_guard<std::mutex> lock(fallbackMutex_);
        if (!fallbackReady_.load(std::memory_order_relaxed)) {
            tbb::this_task_arena::isolate([&] {
                auto rt = std::make_unique<RayTracedShadows>();
                ShadowOptions all = options_;
                all.maxLights = std::numeric_limits<int>::max();
                rt->build(*scene_, all, *pool_);
                fallback_ = std::move(rt);
            });
            fallbackReady_.store(true, std::memory_order_release);
        }
    }
    const FloatL traced =
        fallback_->visibility(p, ng, hardLights_[size_t(light.source)], other, pixel);
    return simd::select(other, traced, v);
}

size_t ScreenShadows::memoryBytes() const {
    size_t b = 0;
    for (const auto& m : masks_) b += m.capacity() * sizeof(float);
    if (fallbackReady_.load()) b += fallback_->memoryBytes();
    return b;
}

}  // namespace lucerna::shadows
