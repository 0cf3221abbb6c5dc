#include "option_checks.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <system_error>

#include "core/error.h"
#include "io/image_io.h"
#include "scene/render_settings.h"

namespace lucerna::cli {

namespace {

// A decimal integer of digits only, in 1..kMaxDimension; false otherwise (overflow too).
bool parseSide(std::string_view text, int& out) {
    if (text.empty() ||
        !std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); }))
        return false;
    long long v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size()) {
        v = -1;  // too many digits: reported as out of range below
    }
    out = v >= 1 && v <= RenderSettings::kMaxDimension ? int(v) : -1;
    return true;
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

}  // namespace

std::pair<int, int> parseSize(const std::string& text, const std::string& flag) {
    const size_t x = text.find_first_of("xX");
    int w = 0, h = 0;
    if (x == std::string::npos || !parseSide(std::string_view(text).substr(0, x), w) ||
        !parseSide(std::string_view(text).substr(x + 1), h))
        throw CLI::ValidationError(flag,
                                   "expected WIDTHxHEIGHT, e.g. 1280x720, got '" + text + "'");
    if (w < 0 || h < 0)
        throw CLI::ValidationError(flag, fmt::format("each side must be in 1..{}, got '{}'",
                                                     RenderSettings::kMaxDimension, text));
    return {w, h};
}

void checkImageOutput(const std::string& path, const std::string& flag) {
    if (path.empty())
        throw CLI::ValidationError(flag, fmt::format("expected an image file name ({}), got ''",
                                                     writableImageExtensions()));
    if (!isWritableImagePath(path))
        throw CLI::ValidationError(
            flag, fmt::format("'{}': unknown image extension '{}', expected {}", path,
                              std::filesystem::path(path).extension().string(),
                              writableImageExtensions()));
    checkOutputFolder(path);
}

void checkPngOutput(const std::string& path, const std::string& flag) {
    if (path.empty() || lower(std::filesystem::path(path).extension().string()) != ".png")
        throw CLI::ValidationError(
            flag, fmt::format("expected a file name ending in .png, got '{}'", path));
    checkOutputFolder(path);
}

void checkFileOutput(const std::string& path, const std::string& flag) {
    if (path.empty()) throw CLI::ValidationError(flag, "expected a file name, got ''");
    checkOutputFolder(path);
}

void checkOutputDirectory(const std::string& path, const std::string& flag, bool create) {
    namespace fs = std::filesystem;
    if (path.empty()) throw CLI::ValidationError(flag, "expected a folder, got ''");
    std::error_code error;
    if (create && !fs::is_directory(path, error)) {
        fs::create_directories(path, error);
        if (error) fail("{}: cannot create the folder: {}", path, error.message());
    }
    if (!fs::is_directory(path, error)) fail("{}: the folder does not exist", path);
    if (::access(path.c_str(), W_OK | X_OK) != 0)
        fail("{}: the folder is not writable ({})", path, std::generic_category().message(errno));
}

}  // namespace lucerna::cli
