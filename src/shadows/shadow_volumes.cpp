// Stenciled shadow volumes, z-fail (the technique is documented in shadow_volumes.h and
// docs/techniques/shadow-volumes.md).
#include "shadows/shadow_volumes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "core/error.h"
#include "core/timer.h"

namespace lucerna::shadows {

namespace {

// Exact bits of a coordinate, with −0 and +0 made equal (the same point).
uint32_t positionBits(float f) {
    if (f == 0.0f) return 0;
    uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

struct PositionKey {
    std::array<uint32_t, 3> bits;
    bool operator==(const PositionKey&) const = default;
};
struct PositionHash {
    size_t operator()(const PositionKey& k) const {
        uint64_t h = 0x9e3779b97f4a7c15ull;
        for (uint32_t b : k.bits) h = (h ^ b) * 0xff51afd7ed558ccdull;
        return size_t(h ^ (h >> 29));
    }
};

// Generalised winding number of a closed mesh around q: the sum of the solid angles of its
// triangles seen from q over 4π (Van Oosterom & Strackee's formula for one triangle's angle).
// 1 inside a mesh whose triangles face outwards, −1 inside one facing inwards, 0 outside.
double windingNumber(const Mesh& mesh, const MeshAdjacency& adj, Vec3f q) {
    double sum = 0;
    const size_t triangles = mesh.triangleCount();
    for (size_t t = 0; t < triangles; ++t) {
        if (adj.collapsed[t]) continue;
        double v[3][3];
        for (int k = 0; k < 3; ++k) {
            const Vec3f p = mesh.positions[mesh.indices[3 * t + size_t(k)]];
            v[k][0] = double(p.x) - q.x;
            v[k][1] = double(p.y) - q.y;
            v[k][2] = double(p.z) - q.z;
        }
        auto dot = [](const double* a, const double* b) {
            return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        };
        const double* a = v[0];
        const double* b = v[1];
        const double* c = v[2];
        const double bc[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2],
                              b[0] * c[1] - b[1] * c[0]};
        const double la = std::sqrt(dot(a, a)), lb = std::sqrt(dot(b, b)),
                     lc = std::sqrt(dot(c, c));
        const double num = dot(a, bc);
        const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
        sum += 2.0 * std::atan2(num, den);
    }
    return sum / (4.0 * M_PI);
}

bool inside(const Bounds3f& b, Vec3f p) {
    return p.x >= b.lo.x && p.x <= b.hi.x && p.y >= b.lo.y && p.y <= b.hi.y && p.z >= b.lo.z &&
           p.z <= b.hi.z;
}

Vec3f xyz(Vec4f v) {
    return {v.x, v.y, v.z};
}

}  // namespace

size_t MeshAdjacency::memoryBytes() const {
    return opposite.capacity() * sizeof(int32_t) + collapsed.capacity();
}

MeshAdjacency buildAdjacency(const Mesh& mesh) {
    MeshAdjacency a;
    a.fingerprint = mesh.fingerprint();
    const size_t triangles = mesh.triangleCount();
    // Weld: one id per distinct position, so split normals or UV seams do not open the mesh.
    std::unordered_map<PositionKey, uint32_t, PositionHash> ids;
    ids.reserve(mesh.positions.size());
    std::vector<uint32_t> weld(mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        const Vec3f p = mesh.positions[i];
        const PositionKey key{{positionBits(p.x), positionBits(p.y), positionBits(p.z)}};
        weld[i] = ids.try_emplace(key, uint32_t(ids.size())).first->second;
    }
    // Directed edges (u → v) by welded ids; an edge seen twice the same way is non-manifold.
    constexpr int32_t kShared = -2;
    a.opposite.assign(3 * triangles, -1);
    a.collapsed.assign(triangles, 0);
    std::unordered_map<uint64_t, int32_t> edges;
    edges.reserve(3 * triangles);
    auto key = [](uint32_t u, uint32_t v) { return (uint64_t(u) << 32) | v; };
    size_t used = 0;
    for (size_t t = 0; t < triangles; ++t) {
        const uint32_t w[3] = {weld[mesh.indices[3 * t]], weld[mesh.indices[3 * t + 1]],
                               weld[mesh.indices[3 * t + 2]]};
        if (w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) {
            a.collapsed[t] = 1;
            continue;
        }
        ++used;
        for (int k = 0; k < 3; ++k) {
            auto [it, fresh] = edges.try_emplace(key(w[k], w[(k + 1) % 3]), int32_t(3 * t + k));
            if (!fresh) it->second = kShared;
        }
    }
    bool closed = used > 0;
    for (size_t t = 0; t < triangles; ++t) {
        if (a.collapsed[t]) continue;
        const uint32_t w[3] = {weld[mesh.indices[3 * t]], weld[mesh.indices[3 * t + 1]],
                               weld[mesh.indices[3 * t + 2]]};
        for (int k = 0; k < 3; ++k) {
            const uint32_t u = w[k], v = w[(k + 1) % 3];
            const auto own = edges.find(key(u, v));
            const auto rev = edges.find(key(v, u));
            if (own->second != kShared && rev != edges.end() && rev->second >= 0)
                a.opposite[3 * t + size_t(k)] = rev->second;
            else
                closed = false;
        }
    }
    a.closed = closed;
    return a;
}

const MeshAdjacency& ShadowVolumes::adjacency(const Scene& scene, int mesh) {
    if (adjacency_.size() < scene.meshes.size()) {
        adjacency_.resize(scene.meshes.size());
        adjacencyValid_.resize(scene.meshes.size(), 0);
    }
    const Mesh& m = scene.meshes[size_t(mesh)];
    MeshAdjacency& a = adjacency_[size_t(mesh)];
    if (!adjacencyValid_[size_t(mesh)] || a.fingerprint != m.fingerprint()) {
        a = buildAdjacency(m);
        adjacencyValid_[size_t(mesh)] = 1;
    }
    return a;
}

size_t ShadowVolumes::memoryBytes() const {
    size_t b = fb_.memoryBytes();
    for (const MeshAdjacency& a : adjacency_) b += a.memoryBytes();
    for (const auto& c : clip_) b += c.x.capacity() * 4 * sizeof(float);
    for (const auto& v : volume_) b += v.capacity() * sizeof(uint32_t);
    for (const auto& v : turned_) b += v.capacity() * sizeof(uint32_t);
    for (const auto& e : extruded_) b += e.capacity() * sizeof(Vec4f);
    return b;
}

namespace {

// Step 2's projection. Perspective: the camera's with the far plane at infinity. For OpenGL's
// matrix, row 2 = A·V₂ + B·e₄ and row 3 = −V₂ (V₂ the view matrix's z row), so
// A = −(row₂·row₃)/(row₃·row₃) over the xyz parts, B = row₂[3] + A·row₃[3], and the near
// distance n = B/(A − 1). The infinite-far row is z = w − 2n: z_ndc = 1 − 2n/w, which is −1 at
// the near plane and tends to 1 at infinity; a point (d, 0) gets z = w exactly, because both
// are the same dot product. Orthographic: the camera's (fitOrthographicFar moves its far plane).
Mat4f volumeProjection(const Mat4f& camera, bool perspective) {
    Mat4f volumeFromWorld = camera;
    if (perspective) {
        const Vec3f r2{camera.m[2][0], camera.m[2][1], camera.m[2][2]};
        const Vec3f r3{camera.m[3][0], camera.m[3][1], camera.m[3][2]};
        const float A = -dot(r2, r3) / dot(r3, r3);
        const float B = camera.m[2][3] + A * camera.m[3][3];
        const float zNear = B / (A - 1.0f);
        if (!(zNear > 0.0f) || !std::isfinite(zNear))
            fail("shadow volumes: the camera's projection has no positive near plane (n = {})",
                 zNear);
        for (int j = 0; j < 4; ++j) volumeFromWorld.m[2][j] = camera.m[3][j];
        volumeFromWorld.m[2][3] = camera.m[3][3] - 2.0f * zNear;
    }
    return volumeFromWorld;
}

}  // namespace

void ShadowVolumes::computeMask(const ScreenInputs& frame, int source, std::span<float> out) {
    Timer totalTimer;
    stats_ = {};
    const Scene& scene = frame.scene;
    const CameraSamples& samples = frame.samples;
    if (!beginMask("shadow volumes", frame, source, out)) return;

    VolumeLight light;
    light.world = homogeneousPosition(scene.lights[size_t(source)], source, "shadow volumes");
    light.position = xyz(light.world);
    const Mat4f& camera = frame.clipFromWorld;
    light.perspective = camera.m[3][0] != 0 || camera.m[3][1] != 0 || camera.m[3][2] != 0;
    Mat4f volumeFromWorld = volumeProjection(camera, light.perspective);
    // Orthographic: volumes end at a finite distance beyond the scene's bounding sphere.
    const Bounds3f sceneBounds = scene.bounds();
    light.centre = sceneBounds.empty() ? Vec3f{0, 0, 0} : sceneBounds.center();
    light.radius =
        sceneBounds.empty() ? 1.0f : std::max(0.5f * length(sceneBounds.extent()), 1e-3f);

    // Steps 3 and 4, per object: triangle states, X∞ of every vertex (homogeneous, object
    // space) and the index lists.
    const size_t objects = scene.objects.size();
    clip_.resize(objects);
    volume_.resize(objects);
    turned_.resize(objects);
    extruded_.resize(objects);
    for (size_t o = 0; o < objects; ++o) buildObjectVolume(scene, o, light);
    if (!light.perspective) fitOrthographicFar(scene, camera, volumeFromWorld);
    transformVolumes(frame, volumeFromWorld, light.perspective);

    // Step 2 (drawn after the volumes are built, from the same clip-space vertices), step 5,
    // then the mask.
    drawOccluderDepth(frame);
    countVolumes(frame);
    // Lit where no volume encloses the point.
    const int width = samples.width, height = samples.height;
    frame.pool.parallelFor(height, 8, [&](int64_t y0, int64_t y1) {
        for (int64_t y = y0; y < y1; ++y)
            for (int x = 0; x < width; ++x) {
                const size_t i = size_t(y) * size_t(width) + size_t(x);
                if (samples.covered[i]) out[i] = fb_.stencilAt(x, int(y)) == 0 ? 1.0f : 0.0f;
            }
    });
    stats_.totalMs = totalTimer.elapsedMs();
}

void ShadowVolumes::buildObjectVolume(const Scene& scene, size_t o, const VolumeLight& light) {
    const Object& obj = scene.objects[o];
    if (obj.mesh < 0 || size_t(obj.mesh) >= scene.meshes.size())
        fail("shadow volumes: object {} uses mesh {} ({} meshes)", o, obj.mesh,
             scene.meshes.size());
    std::vector<uint32_t>& vol = volume_[o];
    std::vector<uint32_t>& turned = turned_[o];
    std::vector<Vec4f>& ext = extruded_[o];
    vol.clear();
    turned.clear();
    const Mesh& mesh = scene.meshes[size_t(obj.mesh)];
    const size_t nv = mesh.positions.size(), triangles = mesh.triangleCount();
    ext.assign(nv, Vec4f{0, 0, 0, 1});
    if (triangles == 0) return;
    bool invertible = false;
    const Mat4f objectFromWorld = inverse(obj.worldFromObject, &invertible);
    if (!invertible) return;  // a flattened object: its triangles have no area
    const MeshAdjacency& adj = adjacency(scene, obj.mesh);
    Vec4f L;  // the light in object space
    if (light.world.w == 0.0f) {
        const Vec3f v = objectFromWorld.vector(light.position);
        L = {v.x, v.y, v.z, 0.0f};
    } else {
        const Vec3f p = objectFromWorld.point(light.position);
        L = {p.x, p.y, p.z, 1.0f};
    }
    const Vec3f Lxyz = xyz(L);
    // A light inside a closed mesh: the inside faces it, so the caps are the triangles that
    // face away, turned.
    bool lightInside = false;
    if (adj.closed && L.w != 0.0f && inside(mesh.bounds(), Lxyz))
        lightInside = windingNumber(mesh, adj, Lxyz) > 0.5;
    if (adj.closed)
        ++stats_.closedMeshes;
    else
        ++stats_.openMeshes;
    stats_.lightInside += lightInside ? 1 : 0;

    const float homothety = classifyTriangles(obj, mesh, adj, L, lightInside, light);
    extrude(mesh, objectFromWorld, L, homothety, light, ext);
    appendVolume(mesh, adj, light.perspective && L.w == 0.0f, vol, turned);
    stats_.volumeTriangles += (vol.size() + turned.size()) / 3;
}

// Step 3: the state of every triangle, +1 a cap as wound, −1 a cap turned round, 0 no cap.
// Returns the homothety of the back caps about the light (orthographic camera, local light).
float ShadowVolumes::classifyTriangles(const Object& obj, const Mesh& mesh,
                                       const MeshAdjacency& adj, const Vec4f& L, bool lightInside,
                                       const VolumeLight& light) {
    const size_t triangles = mesh.triangleCount();
    const Vec3f Lxyz = xyz(L);
    state_.assign(triangles, 0);
    float homothety = 2.0f;  // orthographic, local light: the back caps' scale about L
    for (size_t t = 0; t < triangles; ++t) {
        if (adj.collapsed[t]) continue;
        const uint32_t* idx = mesh.indices.data() + 3 * t;
        const Vec3f a = mesh.positions[idx[0]], b = mesh.positions[idx[1]],
                    c = mesh.positions[idx[2]];
        const float side = dot(cross(b - a, c - a), Lxyz - a * L.w);
        int8_t s;
        if (adj.closed)
            s = lightInside ? (side < 0.0f ? -1 : 0) : (side > 0.0f ? 1 : 0);
        else
            s = side > 0.0f ? 1 : side < 0.0f ? -1 : 0;
        // A corner at the light has no direction to extrude along; its triangle's plane
        // contains the light, so it casts nothing.
        if (s != 0 && L.w != 0.0f && (a == Lxyz || b == Lxyz || c == Lxyz)) s = 0;
        state_[t] = s;
        if (s != 0 && !light.perspective && L.w != 0.0f) {
            // The back cap L + S·(q − L) lies beyond the scene's bounding sphere when
            // S·dist(L, plane) ≥ |L − centre| + radius (world units).
            const Vec3f wa = obj.worldFromObject.point(a), wb = obj.worldFromObject.point(b),
                        wc = obj.worldFromObject.point(c);
            const Vec3f n = cross(wb - wa, wc - wa);
            const float dist = std::abs(dot(n, light.position - wa)) / length(n);
            const float need =
                (length(light.position - light.centre) + light.radius) / std::max(dist, 1e-30f);
            homothety = std::max(homothety, 1.0f + need);
        }
    }
    return std::min(homothety, 1e4f);
}

// Step 4: X∞ per vertex (object space, homogeneous).
void ShadowVolumes::extrude(const Mesh& mesh, const Mat4f& objectFromWorld, const Vec4f& L,
                            float homothety, const VolumeLight& light,
                            std::vector<Vec4f>& ext) const {
    const Vec3f Lxyz = xyz(L);
    const Vec3f dirObject = Lxyz * -1.0f;  // directional: the way light travels
    const Vec3f dirWorld = light.position * -1.0f;
    const float slab = 4.0f * light.radius;  // orthographic, directional: beyond the bounds
    const Vec3f translateObject = objectFromWorld.vector(dirWorld * slab);
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        const Vec3f p = mesh.positions[i];
        if (light.perspective) {
            const Vec3f d = L.w == 0.0f ? dirObject : p - Lxyz;
            ext[i] = {d.x, d.y, d.z, 0.0f};
        } else if (L.w == 0.0f) {
            const Vec3f q = p + translateObject;
            ext[i] = {q.x, q.y, q.z, 1.0f};
        } else {
            const Vec3f q = Lxyz + (p - Lxyz) * homothety;
            ext[i] = {q.x, q.y, q.z, 1.0f};
        }
    }
}

// Steps 3 and 4's index lists: caps, back caps and sides of the triangles state_ marks. X∞ of
// vertex i is vertex nv + i; with onePoint (every X∞ the same point) the back caps and the
// sides' second triangles vanish.
void ShadowVolumes::appendVolume(const Mesh& mesh, const MeshAdjacency& adj, bool onePoint,
                                 std::vector<uint32_t>& vol, std::vector<uint32_t>& turned) {
    const auto far = uint32_t(mesh.positions.size());
    for (size_t t = 0; t < mesh.triangleCount(); ++t) {
        const int8_t s = state_[t];
        if (s == 0) continue;
        const uint32_t* idx = mesh.indices.data() + 3 * t;
        std::vector<uint32_t>& caps = s > 0 ? vol : turned;
        caps.insert(caps.end(), idx, idx + 3);  // original order: bit-identical depths
        ++stats_.capTriangles;
        // The oriented triangle (o0, o1, o2) faces the light; its back cap runs reversed.
        const uint32_t o0 = idx[0], o1 = s > 0 ? idx[1] : idx[2], o2 = s > 0 ? idx[2] : idx[1];
        if (!onePoint) vol.insert(vol.end(), {far + o0, far + o2, far + o1});
        for (int k = 0; k < 3; ++k) {
            const int32_t opposite = adj.opposite[3 * t + size_t(k)];
            if (opposite >= 0 && state_[size_t(opposite) / 3] == s) continue;  // interior
            uint32_t u = idx[k], v = idx[(k + 1) % 3];
            if (s < 0) std::swap(u, v);
            // The side quad of the oriented edge u → v, facing out of the volume.
            vol.insert(vol.end(), {v, u, far + u});
            if (!onePoint) vol.insert(vol.end(), {v, far + u, far + v});
            ++stats_.silhouetteEdges;
        }
    }
}

// Step 4, orthographic: move the far plane out to the farthest X∞ (depth stays affine).
void ShadowVolumes::fitOrthographicFar(const Scene& scene, const Mat4f& camera,
                                       Mat4f& volumeFromWorld) const {
    float zmax = 1.0f;
    for (size_t o = 0; o < scene.objects.size(); ++o) {
        if (volume_[o].empty() && turned_[o].empty()) continue;
        const Mat4f m = camera * scene.objects[o].worldFromObject;
        for (const Vec4f& x : extruded_[o]) zmax = std::max(zmax, (m * x).z);
    }
    if (zmax > 1.0f) {
        const float k = 2.0f / ((zmax + 1.0f) * 1.001f);
        for (int j = 0; j < 4; ++j)
            volumeFromWorld.m[2][j] = k * camera.m[2][j] + (k - 1.0f) * camera.m[3][j];
    }
}

// Vertices: each object's clip positions, then its X∞.
void ShadowVolumes::transformVolumes(const ScreenInputs& frame, const Mat4f& volumeFromWorld,
                                     bool perspective) {
    const Scene& scene = frame.scene;
    for (size_t o = 0; o < scene.objects.size(); ++o) {
        const Object& obj = scene.objects[o];
        const Mesh& mesh = scene.meshes[size_t(obj.mesh)];
        const Mat4f clipFromObject = volumeFromWorld * obj.worldFromObject;
        raster::ClipVertices& cv = clip_[o];
        raster::transformToClip(frame.pool, clipFromObject, mesh.positions, cv);
        const size_t nv = mesh.positions.size();
        if (volume_[o].empty() && turned_[o].empty()) continue;
        cv.resize(2 * nv);
        for (size_t i = 0; i < nv; ++i) {
            Vec4f c = clipFromObject * extruded_[o][i];
            if (perspective) c.z = c.w;  // on the infinite far plane (exact, see above)
            cv.x[nv + i] = c.x;
            cv.y[nv + i] = c.y;
            cv.z[nv + i] = c.z;
            cv.w[nv + i] = c.w;
        }
    }
}

// Step 2: depth of the opaque objects, as the camera pass culls them.
void ShadowVolumes::drawOccluderDepth(const ScreenInputs& frame) {
    Timer depthTimer;
    const Scene& scene = frame.scene;
    const int width = frame.samples.width, height = frame.samples.height;
    if (fb_.width() != width || fb_.height() != height) fb_.resize(width, height);
    fb_.clear(frame.pool, {0, 0, 0, 0}, 1.0f, 0);
    std::vector<raster::DrawCall> draws;
    for (size_t o = 0; o < scene.objects.size(); ++o) {
        const Object& obj = scene.objects[o];
        const Material& m = scene.materials[size_t(obj.material)];
        if (m.transparent()) continue;
        raster::DrawCall d;
        d.vertices = &clip_[o];
        d.indices = scene.meshes[size_t(obj.mesh)].indices;
        d.cull = m.doubleSided ? raster::CullMode::None : raster::CullMode::Back;
        d.drawId = uint32_t(o);
        draws.push_back(d);
    }
    raster::PassState depthState;
    depthState.colorWrite = false;
    frame.rasterizer.draw(frame.pool, draws, depthState, raster::DepthOnlyProgram{}, fb_);
    stats_.depthMs = depthTimer.elapsedMs();
}

// Step 5: the volumes, z-fail counting in the stencil.
void ShadowVolumes::countVolumes(const ScreenInputs& frame) {
    Timer volumeTimer;
    auto st =
        raster::PassState::stencilOnly(raster::CompareFunc::Less, raster::CompareFunc::Always, 0);
    st.stencil.front.depthFail = raster::StencilOp::DecrementWrap;
    st.stencil.back.depthFail = raster::StencilOp::IncrementWrap;
    std::vector<raster::DrawCall> draws;
    for (int pass = 0; pass < 2; ++pass) {
        draws.clear();
        for (size_t o = 0; o < frame.scene.objects.size(); ++o) {
            const std::vector<uint32_t>& list = pass == 0 ? volume_[o] : turned_[o];
            if (list.empty()) continue;
            raster::DrawCall d;
            d.vertices = &clip_[o];
            d.indices = list;
            d.cull = raster::CullMode::None;
            d.drawId = uint32_t(o);
            draws.push_back(d);
        }
        if (draws.empty()) continue;
        // Turned caps are wound the other way round: swap what their faces count.
        if (pass == 1) std::swap(st.stencil.front, st.stencil.back);
        frame.rasterizer.draw(frame.pool, draws, st, raster::DepthOnlyProgram{}, fb_);
    }
    stats_.volumeMs = volumeTimer.elapsedMs();
}

}  // namespace lucerna::shadows
