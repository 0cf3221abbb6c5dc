#include "io/loader_util.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <fmt/format.h>

#include "core/error.h"
#include "io/image_io.h"
#include "io/scene_loader.h"

namespace lucerna::loader {

namespace fs = std::filesystem;

std::string readWholeFile(const std::string& path, size_t maxBytes) {
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (ec || !fs::exists(status)) fail("{}: file not found", path);
    if (fs::is_directory(status)) fail("{}: is a directory, expected a file", path);
    // A FIFO or device would block or never end.
    if (!fs::is_regular_file(status)) fail("{}: is not a regular file", path);
    std::ifstream in(path, std::ios::binary);
    if (!in) fail("{}: cannot open: {}", path, std::strerror(errno));
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (size < 0) fail("{}: cannot determine the file size", path);
    if (size_t(size) > maxBytes)
        fail("{}: file is {} bytes, more than the {} bytes accepted", path, size, maxBytes);
    in.seekg(0, std::ios::beg);
    std::string bytes(size_t(size), '\0');
    if (size > 0 && !in.read(bytes.data(), size)) fail("{}: read error", path);
    return bytes;
}

std::string lowerExtension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

std::string fileStem(const std::string& path) {
    return fs::path(path).stem().string();
}

std::string resolveBeside(const std::string& base, const std::string& relative) {
    const fs::path rel(relative);
    if (rel.is_absolute()) return rel.lexically_normal().string();
    return (fs::path(base).parent_path() / rel).lexically_normal().string();
}

bool isRegularFile(const std::string& path) {
    std::error_code ec;
    return fs::is_regular_file(path, ec);
}

int findTexture(const Scene& scene, const std::string& key, bool srgb) {
    for (size_t i = 0; i < scene.textures.size(); ++i)
        if (scene.textures[i].path == key && scene.textures[i].srgb == srgb) return int(i);
    return -1;
}

int addTexture(Scene& scene, const std::string& key, bool srgb, TexelImage image) {
    if (int found = findTexture(scene, key, srgb); found >= 0) return found;
    scene.textures.push_back(Texture{key, srgb, std::move(image)});
    return int(scene.textures.size()) - 1;
}

int addTextureFile(Scene& scene, const std::string& path, bool srgb) {
    const std::string key = fs::path(path).lexically_normal().string();
    if (int found = findTexture(scene, key, srgb); found >= 0) return found;
    return addTexture(scene, key, srgb, readTexture(key, srgb));
}

void warn(std::vector<std::string>* warnings, std::string message) {
    if (warnings) warnings->push_back(std::move(message));
}

std::vector<int> loadMeshFileInto(Scene& scene, const std::string& path, const Mat4f& worldFromFile,
                                  std::vector<std::string>* warnings) {
    const std::string ext = lowerExtension(path);
    if (ext == ".obj") return loadObjInto(scene, path, worldFromFile, warnings);
    if (ext == ".gltf" || ext == ".glb") return loadGltfInto(scene, path, worldFromFile, warnings);
    fail("{}: unsupported mesh file extension '{}', expected {}", path, ext, kMeshExtensions);
}

std::string lineColumn(std::string_view text, size_t offset) {
    offset = std::min(offset, text.size());
    size_t line = 1, column = 1;
    for (size_t i = 0; i < offset; ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
    return std::to_string(line) + ":" + std::to_string(column);
}

std::string jsonErrorMessage(const std::exception& e) {
    std::string message = e.what();
    if (size_t p = message.find("] "); message.starts_with("[json") && p != std::string::npos)
        message = message.substr(p + 2);
    if (size_t at = message.find(" at line "); at != std::string::npos)
        if (size_t colon = message.find(": ", at); colon != std::string::npos)
            message.erase(at, colon - at);
    return message;
}

std::string joinNames(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) {
        if (!out.empty()) out += ", ";
        out += n;
    }
    return out;
}

}  // namespace lucerna::loader
