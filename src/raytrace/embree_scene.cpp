// The Embree 3 wrapper (see embree_scene.h): device and scene handles released in destructors,
// Embree's errors recorded by its callback and rethrown as lucerna::Error, world-space copies
// of every mesh shared with Embree (so hit points can be rebuilt), the build inside a oneTBB
// task_arena of the pool's size.
#include "raytrace/embree_scene.h"

#include <embree3/rtcore.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iterator>
#include <mutex>

#include "core/error.h"

namespace lucerna::raytrace {

namespace {

// Embree's error codes by value (rtcore_device.h: RTC_ERROR_NONE = 0 .. RTC_ERROR_CANCELLED = 6).
const char* errorName(RTCError code) {
    constexpr const char* kNames[] = {"no error",          "unknown error", "invalid argument",
                                      "invalid operation", "out of memory", "unsupported CPU",
                                      "cancelled"};
    static_assert(RTC_ERROR_NONE == 0 && RTC_ERROR_CANCELLED == 6);
    const int i = int(code);
    return i >= 0 && i < int(std::size(kNames)) ? kNames[i] : "unknown error";
}

// Mirroring transforms (negative determinant of the linear part) flip the winding.
bool mirrors(const Mat4f& m) {
    const Vec3f c0{m(0, 0), m(1, 0), m(2, 0)}, c1{m(0, 1), m(1, 1), m(2, 1)},
        c2{m(0, 2), m(1, 2), m(2, 2)};
    return dot(cross(c0, c1), c2) < 0;
}

}  // namespace

struct EmbreeScene::Impl {
    // World-space copy of one object's mesh. `positions` has one spare element: Embree reads
    // vertex buffers with 16-byte loads and asks for 4 readable bytes past the last vertex.
    struct Object {
        std::vector<Vec3f> positions;
        std::vector<uint32_t> indices;
        bool mirrored = false;
    };

    // Embree calls onError and onMemory from its own threads: the state they touch is atomic or
    // behind the mutex.
    std::mutex errorMutex;
    std::string firstError;
    std::atomic<bool> hasError{false};
    std::atomic<int64_t> memory{0};
    int64_t memoryLimit = 0;

    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<Object> objects;  // indexed by object (= Embree geometry id)
    Bounds3f bounds;
    float triangleScale = 0.0f;
    size_t triangles = 0;

    ~Impl() {
        // The scene holds the geometries; releasing it, then the device, frees everything
        // Embree allocated (the memory monitor still points here, so this runs first).
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }

    static void passThrough(const RTCFilterFunctionNArguments* args);
    static void onError(void* user, RTCError code, const char* message) {
        auto* self = static_cast<Impl*>(user);
        const std::lock_guard lock(self->errorMutex);
        if (self->hasError.load()) return;
        self->firstError = fmt::format("{} ({})", message ? message : "", errorName(code));
        self->hasError.store(true);
    }

    // Embree's contract: refusing an allocation announced before it happens (post = false)
    // means it never happens, so it is not counted.
    static bool onMemory(void* user, ssize_t bytes, bool post) {
        auto* self = static_cast<Impl*>(user);
        const int64_t now = self->memory.fetch_add(int64_t(bytes)) + int64_t(bytes);
        if (bytes > 0 && self->memoryLimit > 0 && now > self->memoryLimit) {
            if (!post) self->memory.fetch_sub(int64_t(bytes));
            return false;
        }
        return true;
    }

    // Throws the recorded error, naming what the wrapper was doing.
    void check(const char* what) {
        if (!hasError.load(std::memory_order_relaxed)) return;
        const std::lock_guard lock(errorMutex);
        fail("Embree: {} while {}", firstError, what);
    }
};

namespace {
// 16 rays into Embree's packet layout, and the valid lanes as rtcIntersect16/rtcOccluded16
// want them (−1 valid, 0 not).
void packRays(const RayL& r, const simd::MaskL& valid, RTCRay16& ray, int (&validLanes)[16]) {
    const auto put = [](const simd::FloatL& v, float* out) { simd::storeUnaligned(v, out); };
    put(r.origin.x, ray.org_x), put(r.origin.y, ray.org_y), put(r.origin.z, ray.org_z);
    put(r.direction.x, ray.dir_x), put(r.direction.y, ray.dir_y), put(r.direction.z, ray.dir_z);
    put(r.tnear, ray.tnear), put(r.tfar, ray.tfar), put(simd::FloatL(0.0f), ray.time);
    const uint32_t bits = simd::bitsFromMask(valid);
    for (int i = 0; i < 16; ++i) {
        validLanes[i] = (bits >> i) & 1u ? -1 : 0;
        ray.mask[i] = ~0u, ray.id[i] = unsigned(i), ray.flags[i] = 0;
    }
}
}  // namespace

// The occlusion filter of objects shadow rays pass through: every hit rejected.
void EmbreeScene::Impl::passThrough(const RTCFilterFunctionNArguments* args) {
    for (unsigned i = 0; i < args->N; ++i) args->valid[i] = 0;
}

EmbreeScene::EmbreeScene(const Scene& scene, const ThreadPool& pool,
                         const EmbreeSceneOptions& options)
    : impl_(std::make_unique<Impl>()) {
    Impl& s = *impl_;
    s.memoryLimit = options.memoryLimitBytes;

    // The device. A configuration Embree rejects gives no device and no callback: its error
    // code comes from rtcGetDeviceError(nullptr).
    s.device = rtcNewDevice(options.deviceConfig.empty() ? nullptr : options.deviceConfig.c_str());
    if (!s.device)
        fail("Embree: cannot create a device with configuration '{}' ({})", options.deviceConfig,
             errorName(rtcGetDeviceError(nullptr)));
    rtcSetDeviceErrorFunction(s.device, &Impl::onError, &s);
    rtcSetDeviceMemoryMonitorFunction(s.device, &Impl::onMemory, &s);

    s.scene = rtcNewScene(s.device);
    s.check("creating the scene");
    rtcSetSceneFlags(s.scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(s.scene, RTC_BUILD_QUALITY_HIGH);

    // World-space triangles, one geometry per object with triangles.
    s.objects.resize(scene.objects.size());
    for (size_t o = 0; o < scene.objects.size(); ++o) {
        const Object& object = scene.objects[o];
        if (object.mesh < 0 || size_t(object.mesh) >= scene.meshes.size())
            fail("object {} ('{}'): mesh index {} out of range (scene has {} meshes)", o,
                 object.name, object.mesh, scene.meshes.size());
        const Mesh& mesh = scene.meshes[size_t(object.mesh)];
        const size_t triangleCount = mesh.triangleCount();
        if (triangleCount == 0 || mesh.positions.empty()) continue;
        Impl::Object& out = s.objects[o];
        out.mirrored = mirrors(object.worldFromObject);
        out.positions.resize(mesh.positions.size() + 1);
        for (size_t i = 0; i < mesh.positions.size(); ++i) {
            const Vec3f p = object.worldFromObject.point(mesh.positions[i]);
            if (!isFinite(p))
                fail("object {} ('{}'): vertex {} is not finite in world space", o, object.name, i);
            out.positions[i] = p;
        }
        out.indices.assign(mesh.indices.begin(), mesh.indices.begin() + 3 * triangleCount);
        for (size_t t = 0; t < triangleCount; ++t) {
            Bounds3f b;
            for (int k = 0; k < 3; ++k) {
                const uint32_t index = out.indices[3 * t + size_t(k)];
                if (index >= mesh.positions.size())
                    fail(
                        "object {} ('{}'), mesh '{}': triangle {} has vertex index {} out of "
                        "range ({} vertices)",
                        o, object.name, mesh.name, t, index, mesh.positions.size());
                b.expand(out.positions[index]);
            }
            s.bounds.expand(b);
            s.triangleScale = std::max(s.triangleScale, maxComponent(b.extent()));
        }
        s.triangles += triangleCount;

        RTCGeometry geometry = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_TRIANGLE);
        s.check("creating a triangle geometry");
        rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                   out.positions.data(), 0, sizeof(Vec3f), mesh.positions.size());
        rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                   out.indices.data(), 0, 3 * sizeof(uint32_t), triangleCount);
        if (!options.transparentOccludes && object.material >= 0 &&
            size_t(object.material) < scene.materials.size() &&
            scene.materials[size_t(object.material)].transparent())
            rtcSetGeometryOccludedFilterFunction(geometry, &Impl::passThrough);
        rtcCommitGeometry(geometry);
        rtcAttachGeometryByID(s.scene, geometry, unsigned(o));
        rtcReleaseGeometry(geometry);  // the scene keeps its own reference
        s.check("adding an object's triangles");
    }

    // The build, with Embree's TBB tasks confined to an arena of the pool's size. ThreadPool
    // keeps its arena private, so this is a second arena of the same concurrency (arenas share
    // oneTBB's one set of worker threads; no thread is created here).
    tbb::task_arena arena(pool.threadCount());
    arena.execute([&] { rtcCommitScene(s.scene); });
    s.check("building the BVH");
}

EmbreeScene::~EmbreeScene() = default;
EmbreeScene::EmbreeScene(EmbreeScene&&) noexcept = default;
EmbreeScene& EmbreeScene::operator=(EmbreeScene&&) noexcept = default;

bool EmbreeScene::occluded(const Ray& r) const {
    if (!(r.tfar >= r.tnear)) return false;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray;
    ray.org_x = r.origin.x, ray.org_y = r.origin.y, ray.org_z = r.origin.z;
    ray.dir_x = r.direction.x, ray.dir_y = r.direction.y, ray.dir_z = r.direction.z;
    ray.tnear = r.tnear, ray.tfar = r.tfar;
    ray.time = 0.0f, ray.mask = ~0u, ray.id = 0, ray.flags = 0;
    rtcOccluded1(impl_->scene, &context, &ray);
    impl_->check("tracing a shadow ray");
    return ray.tfar == -std::numeric_limits<float>::infinity();
}

simd::MaskL EmbreeScene::occluded(const RayL& r, const simd::MaskL& active, bool coherent) const {
    using simd::FloatL;
    static_assert(simd::kLanes == 16, "rtcOccluded16 takes 16 lanes");
    const simd::MaskL valid = active && (r.tfar >= r.tnear);
    if (simd::none(valid)) return valid;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags =
        coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    RTCRay16 ray;  // 64-byte aligned by its declaration
    alignas(64) int validLanes[16];
    packRays(r, valid, ray, validLanes);
    rtcOccluded16(validLanes, impl_->scene, &context, &ray);
    impl_->check("tracing a packet of shadow rays");
    const FloatL tfar = simd::loadUnaligned(ray.tfar);
    return valid && (tfar == FloatL(-std::numeric_limits<float>::infinity()));
}

Hit EmbreeScene::intersect(const Ray& r) const {
    Hit hit;
    if (!(r.tfar >= r.tnear)) return hit;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray.org_x = r.origin.x, rh.ray.org_y = r.origin.y, rh.ray.org_z = r.origin.z;
    rh.ray.dir_x = r.direction.x, rh.ray.dir_y = r.direction.y, rh.ray.dir_z = r.direction.z;
    rh.ray.tnear = r.tnear, rh.ray.tfar = r.tfar;
    rh.ray.time = 0.0f, rh.ray.mask = ~0u, rh.ray.id = 0, rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &context, &rh);
    impl_->check("tracing a ray");
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
    hit.t = rh.ray.tfar;
    hit.object = int(rh.hit.geomID);
    hit.triangle = int(rh.hit.primID);
    hit.u = rh.hit.u;
    hit.v = rh.hit.v;
    return hit;
}

HitL EmbreeScene::intersect(const RayL& r, const simd::MaskL& active, bool coherent) const {
    using simd::FloatL;
    HitL out;
    const simd::MaskL valid = active && (r.tfar >= r.tnear);
    if (simd::none(valid)) return out;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags =
        coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    RTCRayHit16 rh;  // 64-byte aligned by its declaration
    alignas(64) int validLanes[16];
    packRays(r, valid, rh.ray, validLanes);
    for (int i = 0; i < 16; ++i) {
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(validLanes, impl_->scene, &context, &rh);
    impl_->check("tracing a packet of rays");
    for (int i = 0; i < 16; ++i) {
        if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
        out.t[i] = rh.ray.tfar[i];
        out.u[i] = rh.hit.u[i];
        out.v[i] = rh.hit.v[i];
        out.object[i] = int(rh.hit.geomID[i]);
        out.triangle[i] = int(rh.hit.primID[i]);
    }
    return out;
}

std::array<Vec3f, 3> EmbreeScene::triangle(int object, int tri) const {
    if (object < 0 || size_t(object) >= impl_->objects.size())
        fail("object {} out of range ({} objects)", object, impl_->objects.size());
    const Impl::Object& o = impl_->objects[size_t(object)];
    const size_t base = 3 * size_t(tri);
    if (tri < 0 || base + 3 > o.indices.size())
        fail("triangle {} of object {} out of range ({} triangles)", tri, object,
             o.indices.size() / 3);
    return {o.positions[o.indices[base]], o.positions[o.indices[base + 1]],
            o.positions[o.indices[base + 2]]};
}

Vec3f EmbreeScene::hitPoint(const Hit& hit) const {
    const auto [v0, v1, v2] = triangle(hit.object, hit.triangle);
    return v0 * (1.0f - hit.u - hit.v) + v1 * hit.u + v2 * hit.v;
}

Vec3f EmbreeScene::geometricNormal(const Hit& hit) const {
    const auto [v0, v1, v2] = triangle(hit.object, hit.triangle);
    const Vec3f n = normalize(cross(v1 - v0, v2 - v0));
    return impl_->objects[size_t(hit.object)].mirrored ? -n : n;
}

const Bounds3f& EmbreeScene::bounds() const {
    return impl_->bounds;
}
float EmbreeScene::triangleScale() const {
    return impl_->triangleScale;
}
size_t EmbreeScene::triangleCount() const {
    return impl_->triangles;
}
int64_t EmbreeScene::memoryBytes() const {
    return impl_->memory.load();
}

}  // namespace lucerna::raytrace
