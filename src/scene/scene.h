// A scene: meshes placed by objects, their materials and textures, lights, cameras, the global
// ambient light sA, fog and background. Plain data; a frame reads it and never changes it.
#pragma once

#include <string>
#include <vector>

#include "math/transform.h"
#include "scene/camera.h"
#include "scene/fog.h"
#include "scene/light.h"
#include "scene/material.h"
#include "scene/mesh.h"
#include "scene/texture.h"

namespace lucerna {

// One placed mesh: object space → world space by worldFromObject.
struct Object {
    std::string name;
    int mesh = 0;
    int material = 0;
    Mat4f worldFromObject;
};

struct Scene {
    std::string name = "scene";
    std::vector<Mesh> meshes;
    std::vector<Material> materials;
    std::vector<Texture> textures;
    std::vector<Object> objects;
    std::vector<Light> lights;
    std::vector<Camera> cameras;
    int activeCamera = 0;
    Color3f ambient{0.1f};  // sA, the scene's ambient light
    Color3f background{0.0f};
    Fog fog;

    // Adds and returns the index; conveniences for builders and loaders.
    int addMesh(Mesh mesh);
    int addMaterial(Material material);
    int addObject(int mesh, int material, const Mat4f& worldFromObject, std::string name = {});

    size_t triangleCount() const;  // over all objects
    Bounds3f bounds() const;       // world-space bounds of all objects

    // Throws Error naming the offending object, mesh, material or light index.
    void validate() const;
};

}  // namespace lucerna
