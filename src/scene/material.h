// Everything the lecture's illumination model needs from a surface (DESIGN §4):
// I = mE + sA⊗mA + Σ_k att·spot·shadow·[lA⊗mA + lD⊗mD·max(n·l,0) + f·lS⊗mS·Σ^h].
#pragma once

#include <string>

#include "math/vec.h"

namespace lucerna {

// How a surface point gets texture coordinates: the mesh's UVs, or a mapping function of the
// object-space position (for meshes without UVs).
enum class TextureMapping { Uv, Planar, Cylindrical, Spherical, Box };

enum class TextureWrap { Repeat, Clamp };

// A texture map: an index into Scene::textures (-1: none) and how to sample it.
struct TextureSlot {
    int texture = -1;
    TextureWrap wrap = TextureWrap::Repeat;
    Vec2f scale{1, 1};  // uv' = uv * scale + offset
    Vec2f offset{0, 0};
    bool present() const { return texture >= 0; }
};

struct Material {
    std::string name = "default";
    Color3f ambient{0.2f};    // mA
    Color3f diffuse{0.8f};    // mD
    Color3f specular{0.0f};   // mS
    float shininess = 32.0f;  // h, the Phong exponent (0 allowed: Σ⁰ = 1)
    Color3f emission{0.0f};   // mE

    TextureSlot diffuseMap;   // multiplies mD (and mA, as in MTL/glTF usage); sRGB-decoded
    TextureSlot specularMap;  // multiplies mS
    TextureSlot emissionMap;  // multiplies mE; sRGB-decoded
    TextureMapping mapping = TextureMapping::Uv;

    float reflectivity = 0.0f;  // fraction of light mirrored (ray tracing)
    float opacity = 1.0f;       // 1 − transparency; < 1 renders blended
    float ior = 1.0f;           // index of refraction
    bool doubleSided = false;   // false: back faces are culled

    bool transparent() const { return opacity < 1.0f; }
};

}  // namespace lucerna
