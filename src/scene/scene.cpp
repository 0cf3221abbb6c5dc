#include "scene/scene.h"

#include <cmath>

#include "core/error.h"

namespace lucerna {

int Scene::addMesh(Mesh mesh) {
    meshes.push_back(std::move(mesh));
    return int(meshes.size()) - 1;
}

int Scene::addMaterial(Material material) {
    materials.push_back(std::move(material));
    return int(materials.size()) - 1;
}

int Scene::addObject(int mesh, int material, const Mat4f& worldFromObject, std::string objName) {
    if (objName.empty()) objName = "object" + std::to_string(objects.size());
    objects.push_back({std::move(objName), mesh, material, worldFromObject});
    return int(objects.size()) - 1;
}

size_t Scene::triangleCount() const {
    size_t n = 0;
    for (const Object& o : objects) n += meshes[size_t(o.mesh)].triangleCount();
    return n;
}

Bounds3f Scene::bounds() const {
    Bounds3f b;
    for (const Object& o : objects)
        b.expand(transformBounds(o.worldFromObject, meshes[size_t(o.mesh)].bounds()));
    return b;
}

void Scene::validate() const {
    const std::string context = "scene '" + name + "'";
    for (size_t i = 0; i < meshes.size(); ++i) meshes[i].validate(context);
    for (size_t i = 0; i < objects.size(); ++i) {
        const Object& o = objects[i];
        if (o.mesh < 0 || size_t(o.mesh) >= meshes.size())
            fail("{}: object {} ('{}') refers to mesh {}, expected 0..{}", context, i, o.name,
                 o.mesh, int(meshes.size()) - 1);
        if (o.material < 0 || size_t(o.material) >= materials.size())
            fail("{}: object {} ('{}') refers to material {}, expected 0..{}", context, i, o.name,
                 o.material, int(materials.size()) - 1);
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                if (!std::isfinite(o.worldFromObject.m[r][c]))
                    fail("{}: object {} ('{}') has a NaN or infinite transform", context, i,
                         o.name);
    }
    for (size_t i = 0; i < materials.size(); ++i) {
        const Material& m = materials[i];
        auto slot = [&](const TextureSlot& s, const char* what) {
            if (s.texture >= int(textures.size()) || s.texture < -1)
                fail("{}: material '{}' {} refers to texture {}, expected -1..{}", context, m.name,
                     what, s.texture, int(textures.size()) - 1);
        };
        slot(m.diffuseMap, "diffuse map");
        slot(m.specularMap, "specular map");
        slot(m.emissionMap, "emission map");
        if (!(m.shininess >= 0) || !std::isfinite(m.shininess))
            fail("{}: material '{}' shininess must be finite and >= 0, got {}", context, m.name,
                 m.shininess);
        if (!(m.opacity >= 0 && m.opacity <= 1))
            fail("{}: material '{}' opacity must be in [0, 1], got {}", context, m.name, m.opacity);
    }
    for (size_t i = 0; i < lights.size(); ++i) {
        const Light& l = lights[i];
        if (!(l.intensity >= 0) || !std::isfinite(l.intensity))
            fail("{}: light {} ('{}') intensity must be finite and >= 0, got {}", context, i,
                 l.name, l.intensity);
        if (!(l.attenuation.range > 0))
            fail("{}: light {} ('{}') range must be > 0, got {}", context, i, l.name,
                 l.attenuation.range);
    }
    if (cameras.empty()) fail("{}: has no camera", context);
    if (activeCamera < 0 || size_t(activeCamera) >= cameras.size())
        fail("{}: active camera {} out of range 0..{}", context, activeCamera,
             int(cameras.size()) - 1);
    for (const Camera& c : cameras) c.validate(context);
}

}  // namespace lucerna
