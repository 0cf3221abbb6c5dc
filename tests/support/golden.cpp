// Golden-image comparison (contract in golden.h; workflow in docs/testing.md).
//
// The comparison is on 8-bit bytes, not floats: `actual` is encoded exactly as writePng would
// encode it (encode8 with the same Encoding) and the golden PNG is decoded without any sRGB
// conversion, so "delta 1" means one step of the stored PNG. A pixel differs when any of its
// four channels (alpha included) is off by more than maxChannelDelta; the test passes while at
// most maxDifferingFraction of the pixels differ.
//
// Files: goldens live in LUCERNA_GOLDEN_DIR/NAME.png (tests/golden, committed); on failure
// NAME.actual.png and NAME.diff.png go to LUCERNA_TEST_OUTPUT/golden/ (the build tree).
// The diff image shows the golden as dim grey, pixels over the tolerance in red (brighter for a
// larger delta, full red from a delta of 64) and pixels that differ but within the tolerance in
// blue, so noise and real changes look different.
#include "support/golden.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <vector>

#include "core/error.h"
#include "io/image_io.h"

namespace lucerna::test {

namespace fs = std::filesystem;

namespace {

struct Bytes8 {
    int width = 0, height = 0;
    std::vector<uint8_t> rgba;  // row-major from the top, 4 bytes a pixel
};

// The golden PNG's stored bytes: decoded with srgb = false, every 8-bit value v comes back as
// v / 255 exactly enough that rounding recovers v.
Bytes8 readGoldenBytes(const std::string& path) {
    const Image image = readImage(path, /*srgb=*/false);
    Bytes8 out{image.width(), image.height(), {}};
    out.rgba.reserve(image.pixels().size() * 4);
    for (const Vec4f& p : image.pixels())
        for (int c = 0; c < 4; ++c)
            out.rgba.push_back(uint8_t(std::lround(std::clamp(p[c], 0.0f, 1.0f) * 255.0f)));
    return out;
}

struct Comparison {
    size_t differing = 0;  // pixels with a channel delta over the tolerance
    int worstDelta = 0;
    int worstX = 0, worstY = 0;
    std::vector<int> delta;  // per pixel: largest channel delta
};

Comparison compareBytes(const std::vector<uint8_t>& actual, const Bytes8& golden, int maxDelta) {
    Comparison result;
    const size_t count = size_t(golden.width) * size_t(golden.height);
    result.delta.resize(count);
    for (size_t i = 0; i < count; ++i) {
        int worst = 0;
        for (int c = 0; c < 4; ++c)
            worst = std::max(worst, std::abs(int(actual[4 * i + c]) - int(golden.rgba[4 * i + c])));
        result.delta[i] = worst;
        if (worst > maxDelta) ++result.differing;
        if (worst > result.worstDelta) {
            result.worstDelta = worst;
            result.worstX = int(i % size_t(golden.width));
            result.worstY = int(i / size_t(golden.width));
        }
    }
    return result;
}

// Bytes → Image whose Encoding::Linear encoding gives those bytes back exactly.
Image imageFromBytes(int width, int height, const std::vector<uint8_t>& rgba) {
    Image image(width, height);
    for (size_t i = 0; i < image.pixels().size(); ++i)
        image.pixels()[i] = {rgba[4 * i] / 255.0f, rgba[4 * i + 1] / 255.0f,
                             rgba[4 * i + 2] / 255.0f, rgba[4 * i + 3] / 255.0f};
    return image;
}

Image diffImage(const Bytes8& golden, const Comparison& comparison, int maxDelta) {
    std::vector<uint8_t> rgba(golden.rgba.size());
    for (size_t i = 0; i < comparison.delta.size(); ++i) {
        const uint8_t* g = &golden.rgba[4 * i];
        const int grey = (54 * g[0] + 183 * g[1] + 19 * g[2]) / 256 / 3;  // dim luma
        const int d = comparison.delta[i];
        uint8_t* out = &rgba[4 * i];
        if (d > maxDelta) {
            out[0] = uint8_t(128 + 127 * std::min(d, 64) / 64);
            out[1] = out[2] = 0;
        } else if (d > 0) {
            out[0] = out[1] = uint8_t(grey);
            out[2] = uint8_t(std::min(255, grey + 96));
        } else {
            out[0] = out[1] = out[2] = uint8_t(grey);
        }
        out[3] = 255;
    }
    return imageFromBytes(golden.width, golden.height, rgba);
}

bool approving() {
    const char* value = std::getenv("LUCERNA_APPROVE");
    return value && std::string(value) == "1";
}

void removeQuietly(const std::string& path) {
    std::error_code ignored;
    fs::remove(path, ignored);
}

}  // namespace

std::string testOutputPath(const std::string& fileName) {
    const fs::path path = fs::path(LUCERNA_TEST_OUTPUT) / fileName;
    std::error_code error;
    fs::create_directories(path.parent_path(), error);
    if (error)
        fail("{}: cannot create test output folder: {}", path.parent_path().string(),
             error.message());
    return path.string();
}

std::string testDataPath(const std::string& fileName) {
    return (fs::path(LUCERNA_TEST_DATA) / fileName).string();
}

GoldenResult compareWithGolden(const Image& actual, const std::string& name,
                               GoldenTolerance tolerance, Encoding encoding) {
    const std::string goldenPath = (fs::path(LUCERNA_GOLDEN_DIR) / (name + ".png")).string();
    try {
        if (name.empty()) return {false, "golden image name is empty"};
        if (actual.empty())
            return {false, fmt::format("golden '{}': the actual image is empty", name)};
        const std::string actualPath = testOutputPath("golden/" + name + ".actual.png");
        const std::string diffPath = testOutputPath("golden/" + name + ".diff.png");
        const std::vector<uint8_t> actualBytes = encode8(actual, encoding);

        auto approve = [&](const std::string& why) {
            fs::create_directories(fs::path(goldenPath).parent_path());
            writePng(goldenPath, actual, encoding);
            removeQuietly(actualPath);
            removeQuietly(diffPath);
            return GoldenResult{true, fmt::format("approved: wrote {} ({}); review it before "
                                                  "committing",
                                                  goldenPath, why)};
        };

        // Missing golden.
        if (!fs::exists(goldenPath)) {
            if (approving()) return approve("new golden");
            writePng(actualPath, actual, encoding);
            return {false,
                    fmt::format("golden '{}' does not exist: {}\n  actual image: {}\n  to create "
                                "it, run tools/approve-goldens (or this test with "
                                "LUCERNA_APPROVE=1), then review and commit the new PNG",
                                name, goldenPath, actualPath)};
        }

        Bytes8 golden;
        try {
            golden = readGoldenBytes(goldenPath);
        } catch (const Error& e) {
            if (approving()) return approve("the old golden was unreadable");
            writePng(actualPath, actual, encoding);
            return {false, fmt::format("golden '{}' cannot be read: {}\n  actual image: {}", name,
                                       e.what(), actualPath)};
        }

        // Size mismatch: no per-pixel diff is possible.
        if (golden.width != actual.width() || golden.height != actual.height()) {
            if (approving()) return approve("size changed");
            writePng(actualPath, actual, encoding);
            return {false, fmt::format("golden '{}': size differs: actual {}x{}, golden {}x{} "
                                       "({})\n  actual image: {}",
                                       name, actual.width(), actual.height(), golden.width,
                                       golden.height, goldenPath, actualPath)};
        }

        const Comparison comparison = compareBytes(actualBytes, golden, tolerance.maxChannelDelta);
        const size_t pixels = comparison.delta.size();
        const double allowed = tolerance.maxDifferingFraction * double(pixels);
        const std::string summary = fmt::format(
            "{} of {} pixels ({:.4f}%) differ by more than {} (allowed: {:.0f}); worst delta {} "
            "at ({}, {})",
            comparison.differing, pixels, 100.0 * double(comparison.differing) / double(pixels),
            tolerance.maxChannelDelta, std::floor(allowed), comparison.worstDelta,
            comparison.worstX, comparison.worstY);

        if (double(comparison.differing) <= allowed) {
            // A passing golden is left untouched even when approving, so re-approving on another
            // machine does not churn PNGs over differences the tolerance already accepts.
            removeQuietly(actualPath);
            removeQuietly(diffPath);
            return {true, fmt::format("golden '{}' matches: {}", name, summary)};
        }
        if (approving()) return approve(summary);

        writePng(actualPath, actual, encoding);
        writePng(diffPath, diffImage(golden, comparison, tolerance.maxChannelDelta),
                 Encoding::Linear);
        return {false, fmt::format("golden '{}' differs: {}\n  golden: {}\n  actual: {}\n  diff:   "
                                   "{} (red: over tolerance, blue: within)",
                                   name, summary, goldenPath, actualPath, diffPath)};
    } catch (const std::exception& e) {
        return {false, fmt::format("golden '{}': {}", name, e.what())};
    }
}

}  // namespace lucerna::test
