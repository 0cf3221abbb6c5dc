// Test fixture of the shadow techniques (shadow maps, IZB, shadow volumes, planar shadows):
// the scenes and lights they share, the camera pass (renderCameraSamples, built as the renderer
// builds its draws), the ray-traced hard mask at the same samples (the ground truth), the
// comparison "differ only on exact edges" and PNG output of the masks to LUCERNA_TEST_OUTPUT.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "io/image_io.h"
#include "raster/rasterizer.h"
#include "raytrace/embree_scene.h"
#include "raytrace/shadow_rays.h"
#include "scene/primitives.h"
#include "shading/illumination.h"
#include "shadows/screen_shadows.h"

namespace screen_fixture {

using namespace lucerna;

inline Camera perspectiveCamera(Vec3f eye, Vec3f target, float fov = 50.0f) {
    Camera c;
    c.eye = eye;
    c.target = target;
    c.fovYDeg = fov;
    c.zNear = 0.05f;
    c.zFar = 100.0f;
    return c;
}

// A floor of size × size at y = 0 (`subdivisions` quads a side), one default material, ambient
// sA; with*() add casters to it.
inline Scene shadowFloor(float ambient = 0.0f, int subdivisions = 1, float size = 10.0f) {
    Scene s;
    s.ambient = Color3f(ambient);
    s.addMaterial(Material{});
    s.addObject(s.addMesh(makePlane(size, subdivisions)), 0, Mat4f{}, "floor");
    return s;
}
// A unit box standing at the origin.
inline Scene withBox(Scene s) {
    s.addObject(s.addMesh(makeBox({1, 1, 1})), 0, translate({0, 0.5f, 0}), "box");
    return s;
}
// Two spheres over the floor at different heights (their shadows overlap for oblique light).
inline Scene withSpheres(Scene s, int slices = 64, int stacks = 32) {
    const int sphere = s.addMesh(makeSphere(0.5f, slices, stacks));
    s.addObject(sphere, 0, translate({-0.8f, 1.0f, -0.3f}), "a");
    s.addObject(sphere, 0, translate({0.7f, 1.6f, 0.6f}) * scale({0.8f, 0.8f, 0.8f}), "b");
    return s;
}
// A torus at `height`, tilted by `tiltDeg` about (1, 0, 0.3): its rim shadows its own inner
// side and the floor through the hole.
inline Scene withTorus(Scene s, float height, float tiltDeg) {
    s.addObject(s.addMesh(makeTorus(0.8f, 0.3f, 48, 24)), 0,
                translate({0, height, 0}) * rotate(tiltDeg, normalize(Vec3f{1, 0, 0.3f})), "torus");
    return s;
}

inline Light directional(Vec3f dir) {
    Light l;
    l.shape = DirectionalLight{normalize(dir)};
    return l;
}
inline Light spot(Vec3f pos, Vec3f target, float outer) {
    Light l;
    SpotLight sp;
    sp.position = pos;
    sp.direction = normalize(target - pos);
    sp.outerDeg = outer;
    sp.innerDeg = outer * 0.8f;
    l.shape = sp;
    return l;
}
inline Light point(Vec3f pos) {
    Light l;
    l.shape = PointLight{pos};
    return l;
}

// One frame's camera pass, kept alive for the technique.
struct CameraPass {
    ThreadPool pool{2};
    raster::Rasterizer rasterizer;
    raster::Framebuffer target;
    shadows::CameraSamples samples;
    std::vector<raster::ClipVertices> clip;
    std::vector<std::vector<Vec3f>> world;
    Mat4f clipFromWorld;

    CameraPass(const Scene& scene, const Camera& camera, int width, int height) {
        clipFromWorld = camera.clipFromWorld(float(width) / float(height));
        clip.resize(scene.objects.size());
        world.resize(scene.objects.size());
        std::vector<raster::DrawCall> draws;
        for (size_t i = 0; i < scene.objects.size(); ++i) {
            const Object& o = scene.objects[i];
            const Mesh& mesh = scene.meshes[size_t(o.mesh)];
            raster::transformToClip(pool, clipFromWorld * o.worldFromObject, mesh.positions,
                                    clip[i]);
            for (Vec3f p : mesh.positions) world[i].push_back(o.worldFromObject.point(p));
            const Material& m = scene.materials[size_t(o.material)];
            if (m.transparent()) continue;
            raster::DrawCall d;
            d.vertices = &clip[i];
            d.indices = mesh.indices;
            d.cull = m.doubleSided ? raster::CullMode::None : raster::CullMode::Back;
            d.drawId = uint32_t(i);
            draws.push_back(d);
        }
        target.resize(width, height);
        shadows::renderCameraSamples(pool, rasterizer, draws, world, target, samples);
    }

    shadows::ScreenInputs frame(const Scene& scene) {
        return shadows::ScreenInputs{scene, pool, rasterizer, clipFromWorld, samples, target};
    }
};

// The ray-traced hard mask of light `source` at every covered sample (1 elsewhere).
inline std::vector<float> rayTracedMask(const Scene& scene, CameraPass& pass, int source) {
    raytrace::EmbreeScene embree(scene, pass.pool);
    const std::vector<shading::PreparedLight> prepared = shading::prepareLights(scene.lights);
    const shading::PreparedLight* light = nullptr;
    for (const auto& p : prepared)
        if (p.source == source) light = &p;
    std::vector<float> out(pass.samples.pixelCount(), 1.0f);
    for (size_t i = 0; i < out.size(); ++i)
        if (pass.samples.covered[i])
            out[i] = raytrace::visibility(embree, pass.samples.position[i], pass.samples.normal[i],
                                          *light);
    return out;
}

struct Comparison {
    size_t covered = 0, differ = 0, offEdge = 0;  // offEdge: differ with no edge within 1 px
    double fraction() const { return covered ? double(differ) / double(covered) : 0.0; }
};

// Pixels where the two masks disagree (hard: > 0.5), and how many of those are not within one
// pixel of an edge of either mask (a neighbour with the other value, or an uncovered one).
inline Comparison compare(const shadows::CameraSamples& s, const std::vector<float>& a,
                          const std::vector<float>& b) {
    Comparison c;
    auto lit = [](float v) { return v > 0.5f; };
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const size_t i = size_t(y) * size_t(s.width) + size_t(x);
            if (!s.covered[i]) continue;
            ++c.covered;
            if (lit(a[i]) == lit(b[i])) continue;
            ++c.differ;
            bool edge = false;
            for (int dy = -1; dy <= 1 && !edge; ++dy)
                for (int dx = -1; dx <= 1 && !edge; ++dx) {
                    const int nx = x + dx, ny = y + dy;
                    if (nx < 0 || ny < 0 || nx >= s.width || ny >= s.height) continue;
                    const size_t j = size_t(ny) * size_t(s.width) + size_t(nx);
                    edge = !s.covered[j] || lit(a[j]) != lit(a[i]) || lit(b[j]) != lit(b[i]);
                }
            if (!edge) ++c.offEdge;
        }
    return c;
}

// mask as grey (uncovered pixels dark blue); mismatches against `truth` in red.
inline void writeMask(const std::string& name, const shadows::CameraSamples& s,
                      const std::vector<float>& mask, const std::vector<float>* truth = nullptr) {
    Image img(s.width, s.height);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const size_t i = size_t(y) * size_t(s.width) + size_t(x);
            Vec4f c{0.05f, 0.05f, 0.2f, 1.0f};
            if (s.covered[i]) {
                const float v = 0.15f + 0.85f * mask[i];
                c = {v, v, v, 1.0f};
                if (truth && ((*truth)[i] > 0.5f) != (mask[i] > 0.5f)) c = {1, 0, 0, 1};
            }
            img.at(x, y) = c;
        }
    std::filesystem::create_directories(LUCERNA_TEST_OUTPUT);
    writePng(std::string(LUCERNA_TEST_OUTPUT) + "/" + name + ".png", img);
}

}  // namespace screen_fixture
