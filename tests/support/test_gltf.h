// A glTF built in memory for the glTF tests: a one-triangle document that a test edits, written
// as .gltf (buffer as a base64 data URI) or .glb (buffer in the BIN chunk).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

namespace lucerna::test {

inline std::string base64(const std::string& bytes) {
    static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const uint32_t v = uint32_t(uint8_t(bytes[i])) << 16 |
                           uint32_t(uint8_t(bytes[i + 1])) << 8 | uint8_t(bytes[i + 2]);
        for (int s = 18; s >= 0; s -= 6) out += kDigits[(v >> s) & 63];
    }
    if (i + 1 == bytes.size()) {
        const uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
        out += kDigits[(v >> 18) & 63];
        out += kDigits[(v >> 12) & 63];
        out += "==";
    } else if (i + 2 == bytes.size()) {
        const uint32_t v = uint32_t(uint8_t(bytes[i])) << 16 | uint32_t(uint8_t(bytes[i + 1])) << 8;
        out += kDigits[(v >> 18) & 63];
        out += kDigits[(v >> 12) & 63];
        out += kDigits[(v >> 6) & 63];
        out += '=';
    }
    return out;
}

template <class T>
void append(std::string& bin, const T& value) {
    bin.append(reinterpret_cast<const char*>(&value), sizeof value);
}

// A one-triangle glTF (positions and uint16 indices, no normals) that tests edit before
// writing it as .gltf (buffer as a base64 data URI) or .glb (buffer in the BIN chunk).
struct TestGltf {
    nlohmann::json doc;
    std::string bin;

    static TestGltf triangle(float x1 = 1.0f, uint16_t lastIndex = 2) {
        TestGltf g;
        for (float v : {0.0f, 0.0f, 0.0f, x1, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f}) append(g.bin, v);
        for (uint16_t i : {uint16_t(0), uint16_t(1), lastIndex}) append(g.bin, i);
        g.bin.append(2, '\0');
        g.doc = nlohmann::json::parse(R"({
          "asset": {"version": "2.0"},
          "scene": 0, "scenes": [{"nodes": [0]}],
          "nodes": [{"name": "n", "mesh": 0}],
          "meshes": [{"name": "m", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
          "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}],
          "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                          {"buffer": 0, "byteOffset": 36, "byteLength": 6}]
        })");
        return g;
    }

    std::string gltf() const {
        nlohmann::json d = doc;
        d["buffers"] = nlohmann::json::array(
            {{{"byteLength", bin.size()},
              {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
        return d.dump(1);
    }

    std::string glb() const {
        nlohmann::json d = doc;
        d["buffers"] = nlohmann::json::array({{{"byteLength", bin.size()}}});
        std::string json = d.dump();
        json.resize((json.size() + 3) & ~size_t(3), ' ');
        std::string body = bin;
        body.resize((body.size() + 3) & ~size_t(3), '\0');
        std::string out;
        append(out, uint32_t(0x46546C67));
        append(out, uint32_t(2));
        append(out, uint32_t(12 + 8 + json.size() + 8 + body.size()));
        append(out, uint32_t(json.size()));
        append(out, uint32_t(0x4E4F534A));
        out += json;
        append(out, uint32_t(body.size()));
        append(out, uint32_t(0x004E4942));
        out += body;
        return out;
    }
};

}  // namespace lucerna::test
