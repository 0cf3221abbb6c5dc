#include "io/loader_util.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include "core/error.h"
#include "io/image_io.h"
#include "io/scene_loader.h"

namespace lucerna::loader {

namespace fs = std::filesystem;

namespace {

// "is not a regular file (FIFO)" and the like for a stat mode that is no regular file.
std::string fileTypeProblem(mode_t mode) {
    if (S_ISDIR(mode)) return "is a directory, expected a file";
    const char* kind = S_ISFIFO(mode)   ? "FIFO"
                       : S_ISCHR(mode)  ? "character device"
                       : S_ISBLK(mode)  ? "block device"
                       : S_ISSOCK(mode) ? "socket"
                                        : "special file";
    return fmt::format("is not a regular file ({})", kind);
}

std::string errnoProblem(int error) {
    switch (error) {
        case ENOENT:
        case ENOTDIR:
            return "file not found";
        case ELOOP:
            return "symlink loop (too many levels of symbolic links)";
        case EACCES:
        case EPERM:
            return "permission denied";
        case ENAMETOOLONG:
            return "file name too long";
        default:
            return std::strerror(error);
    }
}

// Closes a file descriptor on every path out.
struct FileDescriptor {
    int fd = -1;
    ~FileDescriptor() {
        if (fd >= 0) ::close(fd);
    }
};

}  // namespace

std::string fileProblem(const std::string& path) {
    if (path.empty()) return "file not found (empty path)";
    struct stat info {};
    if (::stat(path.c_str(), &info) != 0) return errnoProblem(errno);
    if (!S_ISREG(info.st_mode)) return fileTypeProblem(info.st_mode);
    if (::access(path.c_str(), R_OK) != 0) return errnoProblem(errno);
    return {};
}

bool isRegularFile(const std::string& path) {
    struct stat info {};
    return !path.empty() && ::stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

std::string readWholeFile(const std::string& path, size_t maxBytes) {
    if (path.empty()) fail("(empty path): file not found");
    // O_NONBLOCK: opening a FIFO with no writer returns at once instead of waiting for one;
    // fstat then refuses it (and anything else that is not a regular file) before a read.
    FileDescriptor file{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
    if (file.fd < 0) fail("{}: {}", path, errnoProblem(errno));
    struct stat info {};
    if (::fstat(file.fd, &info) != 0) fail("{}: cannot stat: {}", path, std::strerror(errno));
    if (!S_ISREG(info.st_mode)) fail("{}: {}", path, fileTypeProblem(info.st_mode));
    if (info.st_size < 0) fail("{}: cannot determine the file size", path);
    if (uint64_t(info.st_size) > maxBytes)
        fail("{}: file is {} bytes, more than the {} bytes accepted", path, info.st_size, maxBytes);
    std::string bytes(size_t(info.st_size), '\0');
    size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::read(file.fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
        if (n < 0) fail("{}: read error: {}", path, std::strerror(errno));
        if (n == 0) fail("{}: read error: the file shrank while it was read", path);
        done += size_t(n);
    }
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
    if (ext == ".obj")
        return keepingWarnings(warnings,
                               [&] { return loadObjInto(scene, path, worldFromFile, warnings); });
    if (ext == ".gltf" || ext == ".glb")
        return keepingWarnings(warnings,
                               [&] { return loadGltfInto(scene, path, worldFromFile, warnings); });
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
