#include "scene/mesh.h"

#include <array>
#include <cmath>
#include <cstring>

#include "core/error.h"

namespace lucerna {

Bounds3f Mesh::bounds() const {
    Bounds3f b;
    for (const Vec3f& p : positions) b.expand(p);
    return b;
}

void Mesh::validate(const std::string& context) const {
    if (indices.size() % 3 != 0)
        fail("{}: mesh '{}' has {} indices, expected a multiple of 3", context, name,
             indices.size());
    for (size_t i = 0; i < indices.size(); ++i)
        if (indices[i] >= positions.size())
            fail(
                "{}: mesh '{}' index {} (triangle {}) is {}, expected less than the vertex "
                "count {}",
                context, name, i, i / 3, indices[i], positions.size());
    for (size_t i = 0; i < positions.size(); ++i)
        if (!isFinite(positions[i]))
            fail("{}: mesh '{}' vertex {} has a NaN or infinite coordinate", context, name, i);
    auto checkLength = [&](size_t n, const char* what) {
        if (n != 0 && n != positions.size())
            fail("{}: mesh '{}' has {} {}, expected 0 or one per vertex ({})", context, name, n,
                 what, positions.size());
    };
    checkLength(normals.size(), "normals");
    checkLength(uvs.size(), "texture coordinates");
    checkLength(tangents.size(), "tangents");
    for (size_t i = 0; i < normals.size(); ++i)
        if (!isFinite(normals[i]))
            fail("{}: mesh '{}' normal {} is NaN or infinite", context, name, i);
    for (size_t i = 0; i < tangents.size(); ++i)
        if (!isFinite(tangents[i].xyz()) || !std::isfinite(tangents[i].w))
            fail("{}: mesh '{}' tangent {} is NaN or infinite", context, name, i);
    for (size_t i = 0; i < uvs.size(); ++i)
        if (!std::isfinite(uvs[i].x) || !std::isfinite(uvs[i].y))
            fail("{}: mesh '{}' texture coordinate {} is NaN or infinite", context, name, i);
}

void Mesh::computeNormals() {
    normals.assign(positions.size(), Vec3f{});
    bool overflow = false;
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        uint32_t a = indices[t], b = indices[t + 1], c = indices[t + 2];
        // The cross product's length is twice the area: this is the area weighting.
        Vec3f n = cross(positions[b] - positions[a], positions[c] - positions[a]);
        normals[a] += n;
        normals[b] += n;
        normals[c] += n;
    }
    for (const Vec3f& n : normals) overflow |= !isFinite(n);
    if (overflow) {
        // Coordinates beyond about 1e19 overflow the float sums: the same sums in double.
        std::vector<std::array<double, 3>> sums(positions.size(), {0, 0, 0});
        for (size_t t = 0; t + 2 < indices.size(); t += 3) {
            const uint32_t v[3] = {indices[t], indices[t + 1], indices[t + 2]};
            double e1[3], e2[3];
            for (int k = 0; k < 3; ++k) {
                e1[k] = double(positions[v[1]][k]) - double(positions[v[0]][k]);
                e2[k] = double(positions[v[2]][k]) - double(positions[v[0]][k]);
            }
            const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                                 e1[0] * e2[1] - e1[1] * e2[0]};
            for (uint32_t i : v)
                for (int k = 0; k < 3; ++k) sums[i][k] += n[k];
        }
        for (size_t i = 0; i < sums.size(); ++i) {
            const double* s = sums[i].data();
            const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
            normals[i] = len > 0 && std::isfinite(len)
                             ? Vec3f{float(s[0] / len), float(s[1] / len), float(s[2] / len)}
                             : Vec3f{};
        }
    }
    for (Vec3f& n : normals) {
        n = normalize(n);
        if (dot(n, n) == 0) n = {0, 0, 1};
    }
}

uint64_t Mesh::fingerprint() const {
    uint64_t h = 1469598103934665603ull;
    // FNV-1a over 32-bit words (every field is a 4-byte float or index).
    const auto add = [&](const void* data, size_t words) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < words; ++i) {
            uint32_t w;
            std::memcpy(&w, p + 4 * i, 4);  // the bits of a float or an index
            h = (h ^ w) * 1099511628211ull;
        }
    };
    const uint32_t sizes[2] = {uint32_t(positions.size()), uint32_t(indices.size())};
    add(sizes, 2);
    add(positions.data(), positions.size() * 3);
    add(indices.data(), indices.size());
    return h;
}

}  // namespace lucerna
