// Primary rays and their first hits (see primary_hits.h).
#include "raytrace/primary_hits.h"

#include <cmath>

#include "core/error.h"

namespace lucerna::raytrace {

Ray cameraRay(const Camera& camera, float aspect, float ndcX, float ndcY) {
    // The view frame of lookAt: forward along −z of view space, right = +x, up = +y.
    const Vec3f forward = normalize(camera.target - camera.eye);
    const Vec3f right = normalize(cross(forward, camera.up));
    const Vec3f up = cross(right, forward);
    Ray ray;
    if (camera.projection == Camera::Projection::Orthographic) {
        const float h = camera.orthoHeight * 0.5f;
        const Vec3f o = camera.eye + right * (ndcX * h * aspect) + up * (ndcY * h);
        ray.origin = {o.x, o.y, o.z};
        ray.direction = {forward.x, forward.y, forward.z};
    } else {
        const float t = std::tan(radians(camera.fovYDeg) * 0.5f);
        const Vec3f d = forward + right * (ndcX * t * aspect) + up * (ndcY * t);
        ray.origin = {camera.eye.x, camera.eye.y, camera.eye.z};
        ray.direction = {d.x, d.y, d.z};
    }
    ray.tnear = camera.zNear;
    ray.tfar = camera.zFar;
    return ray;
}

PrimaryHits tracePrimaryHits(const EmbreeScene& scene, const Camera& camera, int width, int height,
                             const ThreadPool& pool) {
    if (width <= 0 || height <= 0) fail("primary rays: size {}x{} is not positive", width, height);
    camera.validate("primary rays");
    PrimaryHits out;
    out.width = width;
    out.height = height;
    const size_t n = size_t(width) * size_t(height);
    for (auto* c : {&out.px, &out.py, &out.pz, &out.nx, &out.ny, &out.nz}) c->assign(n, 0.0f);
    out.hits.assign(n, Hit{});
    const float aspect = float(width) / float(height);
    pool.parallelFor(height, 4, [&](int64_t y0, int64_t y1) {
        for (int64_t y = y0; y < y1; ++y)
            for (int x = 0; x < width; ++x) {
                const float ndcX = 2.0f * (float(x) + 0.5f) / float(width) - 1.0f;
                const float ndcY = 1.0f - 2.0f * (float(y) + 0.5f) / float(height);
                const Hit hit = scene.intersect(cameraRay(camera, aspect, ndcX, ndcY));
                const size_t i = size_t(y) * size_t(width) + size_t(x);
                out.hits[i] = hit;
                if (!hit.valid()) continue;
                const Vec3f p = scene.hitPoint(hit), ng = scene.geometricNormal(hit);
                out.px[i] = p.x, out.py[i] = p.y, out.pz[i] = p.z;
                out.nx[i] = ng.x, out.ny[i] = ng.y, out.nz[i] = ng.z;
            }
    });
    for (const Hit& h : out.hits) out.hitCount += h.valid();
    return out;
}

}  // namespace lucerna::raytrace
