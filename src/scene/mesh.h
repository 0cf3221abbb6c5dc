// An indexed triangle mesh in object space. Attributes are per vertex and either empty or of
// the same length as `positions`; `indices` holds three vertex indices per triangle, counter-
// clockwise seen from the front.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "math/bounds.h"
#include "math/vec.h"

namespace lucerna {

struct Mesh {
    std::string name;
    std::vector<Vec3f> positions;
    std::vector<Vec3f> normals;   // unit length; empty: computed by computeNormals()
    std::vector<Vec2f> uvs;       // origin at the lower left, v up (OpenGL); empty: the
                                  // material's mapping function supplies them
    std::vector<Vec4f> tangents;  // xyz tangent, w handedness (glTF convention); optional
    std::vector<uint32_t> indices;

    size_t vertexCount() const { return positions.size(); }
    size_t triangleCount() const { return indices.size() / 3; }
    Bounds3f bounds() const;

    // Throws Error naming `context` and the offending element when an index is out of range,
    // a coordinate is NaN or infinite, or an attribute array has the wrong length.
    void validate(const std::string& context) const;
    // Area-weighted smooth vertex normals; zero-area triangles contribute nothing and a vertex
    // with no usable triangle gets (0, 0, 1).
    void computeNormals();
    // A 64-bit hash (FNV-1a) of the positions and indices: caches of derived data (shadow
    // volumes' edge adjacency, planar receivers) check it, so a changed or different mesh at
    // the same index is never served stale data. O(size): one multiply per
    // 4 bytes, a few ms per million triangles.
    uint64_t fingerprint() const;
};

}  // namespace lucerna
