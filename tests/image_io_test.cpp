// Image files (src/io/image_io) and the golden-image comparison (tests/support/golden).
// Every test writes under its own folder of the test output tree, emptied first, so tests can
// run in parallel (ctest -j) and leave evidence behind when they fail.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>

#include "core/error.h"
#include "core/image.h"
#include "core/memory_budget.h"
#include "io/image_io.h"
#include "support/golden.h"
#include "support/test_util.h"

namespace lucerna {
namespace {

namespace fs = std::filesystem;
using test::compareWithGolden;
using test::errorOf;
using test::GoldenTolerance;
using test::testOutputPath;

// ---------------------------------------------------------------------------------------------
// Helpers

std::string readBytes(const std::string& path) {
    std::error_code error;
    const auto size = fs::file_size(path, error);
    if (error) return {};
    std::string bytes(size, '\0');
    std::ifstream in(path, std::ios::binary);
    in.read(bytes.data(), std::streamsize(size));
    bytes.resize(size_t(in.gcount()));
    return bytes;
}

void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
}

std::set<std::string> filesIn(const std::string& folder) {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder))
        names.insert(entry.path().filename().string());
    return names;
}

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

// Every pixel distinct; (0, 0) is pure red so orientation mistakes are obvious.
Image testPattern(int width, int height) {
    Image image(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            image.at(x, y) = {float(x) / float(width), float(y) / float(height),
                              0.25f + 0.5f * float((x + y) % 2), 1.0f};
    image.at(0, 0) = {1, 0, 0, 1};
    return image;
}

// Minimal PNG writer for inputs stb cannot make (16-bit, hostile headers): stored (uncompressed)
// zlib blocks, filter 0 on every row.
uint32_t crc32(const std::string& bytes) {
    uint32_t crc = 0xffffffffu;
    for (unsigned char b : bytes) {
        crc ^= b;
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

std::string bigEndian32(uint32_t v) {
    return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

std::string pngChunk(const std::string& type, const std::string& data) {
    return bigEndian32(uint32_t(data.size())) + type + data + bigEndian32(crc32(type + data));
}

std::string makePng(uint32_t width, uint32_t height, int bitDepth, int colourType,
                    const std::string& scanlines, bool withData = true) {
    std::string ihdr = bigEndian32(width) + bigEndian32(height);
    ihdr += {char(bitDepth), char(colourType), 0, 0, 0};
    std::string zlib = {0x78, 0x01};
    size_t pos = 0;
    do {
        const size_t n = std::min<size_t>(65535, scanlines.size() - pos);
        const bool last = pos + n == scanlines.size();
        zlib += {char(last ? 1 : 0), char(n & 0xff), char(n >> 8), char(~n & 0xff),
                 char((~n >> 8) & 0xff)};
        zlib += scanlines.substr(pos, n);
        pos += n;
    } while (pos < scanlines.size());
    uint32_t a = 1, b = 0;
    for (unsigned char c : scanlines) a = (a + c) % 65521, b = (b + a) % 65521;
    zlib += bigEndian32((b << 16) | a);
    std::string png = "\x89PNG\r\n\x1a\n";
    png += pngChunk("IHDR", ihdr);
    if (withData) png += pngChunk("IDAT", zlib);
    return png + pngChunk("IEND", "");
}

class ImageIoTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::path(testOutputPath(std::string("image_io/") + info->name() + "/x"))
                   .parent_path()
                   .string();
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    std::string path(const std::string& name) const { return dir_ + "/" + name; }
    std::string dir_;
};

// ---------------------------------------------------------------------------------------------
// Round trips

TEST_F(ImageIoTest, PngLinearRoundTripIsByteExact) {
    Image image(16, 16);
    for (int i = 0; i < 256; ++i)
        image.pixels()[size_t(i)] = {float(i) / 255.0f, float(255 - i) / 255.0f,
                                     float((i * 7) % 256) / 255.0f, float((i * 13) % 256) / 255.0f};
    writePng(path("a.png"), image, Encoding::Linear);
    const Image back = readImage(path("a.png"), /*srgb=*/false);
    ASSERT_EQ(back.width(), 16);
    ASSERT_EQ(back.height(), 16);
    EXPECT_EQ(encode8(back, Encoding::Linear), encode8(image, Encoding::Linear));
}

// A PNG says how its bytes are encoded, so a viewer shows a linear file as linear: an sRGB
// chunk and gAMA 1/2.2 for sRGB, gAMA 1.0 for linear, right after IHDR, with valid CRCs (zlib's
// crc32 of type and data, computed here bit by bit).
TEST_F(ImageIoTest, PngsAreTaggedWithTheirEncoding) {
    auto crc = [](const std::string& bytes) {
        uint32_t c = 0xffffffffu;
        for (const char b : bytes) {
            c ^= uint8_t(b);
            for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1)));
        }
        return ~c;
    };
    auto be32 = [](const std::string& s, size_t at) {
        return uint32_t(uint8_t(s[at])) << 24 | uint32_t(uint8_t(s[at + 1])) << 16 |
               uint32_t(uint8_t(s[at + 2])) << 8 | uint32_t(uint8_t(s[at + 3]));
    };
    for (const Encoding encoding : {Encoding::Srgb, Encoding::Linear}) {
        SCOPED_TRACE(toString(encoding));
        writePng(path("tagged.png"), Image(4, 2), encoding);
        const std::string png = readBytes(path("tagged.png"));
        std::vector<std::string> types;
        std::map<std::string, std::string> data;
        for (size_t at = 8; at + 12 <= png.size();) {  // length, type, data, CRC
            const size_t length = be32(png, at);
            ASSERT_LE(at + 12 + length, png.size());
            const std::string type = png.substr(at + 4, 4), body = png.substr(at + 4, 4 + length);
            EXPECT_EQ(be32(png, at + 8 + length), crc(body)) << type;
            types.push_back(type);
            data[type] = png.substr(at + 8, length);
            at += 12 + length;
        }
        ASSERT_GE(types.size(), 3u);
        EXPECT_EQ(types.front(), "IHDR");
        EXPECT_EQ(types.back(), "IEND");
        const std::string gamma = data["gAMA"];
        ASSERT_EQ(gamma.size(), 4u);
        if (encoding == Encoding::Srgb) {
            EXPECT_EQ(types[1], "sRGB");
            EXPECT_EQ(data["sRGB"], std::string(1, '\0'));  // perceptual
            EXPECT_EQ(be32(gamma, 0), 45455u);
        } else {
            EXPECT_EQ(types[1], "gAMA");
            EXPECT_EQ(data.count("sRGB"), 0u);
            EXPECT_EQ(be32(gamma, 0), 100000u);
        }
        EXPECT_EQ(readImage(path("tagged.png")).width(), 4);  // still reads
    }
}

TEST_F(ImageIoTest, PngSrgbRoundTripWithinOneStep) {
    Image image(64, 4);
    for (size_t i = 0; i < image.pixels().size(); ++i) {
        const float t = float(i) / float(image.pixels().size() - 1);
        image.pixels()[i] = {t, t * t, std::sqrt(t), 0.5f};
    }
    writePng(path("a.png"), image, Encoding::Srgb);
    const Image back = readImage(path("a.png"), /*srgb=*/true);
    ASSERT_EQ(back.pixels().size(), image.pixels().size());
    for (size_t i = 0; i < image.pixels().size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            // Quantised in sRGB space: half a step there, about 1.1 steps in linear near 1.
            EXPECT_NEAR(linearToSrgb(back.pixels()[i][c]), linearToSrgb(image.pixels()[i][c]),
                        0.5f / 255.0f + 1e-5f);
            EXPECT_NEAR(back.pixels()[i][c], image.pixels()[i][c], 1.2f / 255.0f);
        }
        // Alpha is never sRGB-decoded.
        EXPECT_NEAR(back.pixels()[i].w, 128.0f / 255.0f, 1e-6f);
    }
    // Decoding then re-encoding gives the stored bytes back.
    EXPECT_EQ(encode8(back, Encoding::Srgb), encode8(image, Encoding::Srgb));
}

// The bucketed sRGB encoder against the transfer function itself: every byte's own value
// encodes to that byte, and a sweep of values over [2^-20, 1.5] rounds like
// lround(255·srgb(v)) wherever v is not within float noise of a rounding boundary.
TEST(SrgbEncoding, MatchesTheTransferFunctionEverywhere) {
    Image bytes(256, 1);
    for (int b = 0; b < 256; ++b) {
        const float v = srgbToLinear(float(b) / 255.0f);
        bytes.at(b, 0) = {v, v, v, 1};
    }
    const std::vector<uint8_t> e = encode8(bytes, Encoding::Srgb);
    for (int b = 0; b < 256; ++b) EXPECT_EQ(int(e[size_t(b) * 4]), b) << "byte " << b;

    const int n = 1 << 20;
    Image sweep(n, 1);
    for (int i = 0; i < n; ++i) {
        const float v = std::exp2(-20.0f + 20.6f * float(i) / float(n));
        sweep.at(i, 0) = {v, v, v, 1};
    }
    const std::vector<uint8_t> s = encode8(sweep, Encoding::Srgb);
    int checked = 0;
    for (int i = 0; i < n; ++i) {
        const double x = 255.0 * double(linearToSrgb(sweep.at(i, 0).x));
        if (std::abs(x - std::floor(x) - 0.5) < 1e-3) continue;  // at a boundary
        ASSERT_EQ(int(s[size_t(i) * 4]), int(std::lround(std::min(x, 255.0))))
            << "v " << sweep.at(i, 0).x;
        ++checked;
    }
    EXPECT_GT(checked, n * 99 / 100);
}

TEST_F(ImageIoTest, PngSrgbFlagOnlyAffectsColour) {
    Image image(1, 1, {0.5f, 0.5f, 0.5f, 0.5f});
    writePng(path("a.png"), image, Encoding::Linear);  // stores byte 128 everywhere
    const Vec4f raw = readImage(path("a.png"), false).at(0, 0);
    const Vec4f decoded = readImage(path("a.png"), true).at(0, 0);
    EXPECT_FLOAT_EQ(raw.x, 128.0f / 255.0f);
    EXPECT_NEAR(decoded.x, srgbToLinear(128.0f / 255.0f), 1e-6f);
    EXPECT_LT(decoded.x, 0.25f);  // sRGB 0.5 is about 0.216 linear
    EXPECT_FLOAT_EQ(decoded.w, 128.0f / 255.0f);
}

TEST_F(ImageIoTest, PfmRoundTripIsExactForRgb) {
    Image image(5, 3);
    const float values[] = {0.0f, -1.5f, 1e-20f, 3.14159f, 1e6f, 65504.0f, 123456.789f};
    for (size_t i = 0; i < image.pixels().size(); ++i)
        image.pixels()[i] = {values[i % 7], values[(i + 3) % 7], float(i), 0.25f};
    writePfm(path("a.pfm"), image);
    const Image back = readImage(path("a.pfm"));
    ASSERT_EQ(back.width(), 5);
    ASSERT_EQ(back.height(), 3);
    for (size_t i = 0; i < image.pixels().size(); ++i) {
        EXPECT_EQ(back.pixels()[i].xyz(), image.pixels()[i].xyz()) << "pixel " << i;
        EXPECT_EQ(back.pixels()[i].w, 1.0f);  // PFM has no alpha
    }
}

TEST_F(ImageIoTest, PfmFileLayoutIsHeaderThenBottomRowFirst) {
    const Image image = testPattern(3, 2);
    writePfm(path("a.pfm"), image);
    const std::string bytes = readBytes(path("a.pfm"));
    const std::string header = "PF\n3 2\n-1.0\n";
    ASSERT_EQ(bytes.size(), header.size() + 3 * 2 * 12);
    EXPECT_EQ(bytes.substr(0, header.size()), header);
    // The first float in the file is the red of the bottom-left pixel, (0, 1).
    float first[3];
    std::memcpy(first, bytes.data() + header.size(), 12);
    EXPECT_EQ(first[0], image.at(0, 1).x);
    EXPECT_EQ(first[1], image.at(0, 1).y);
    // The top-left pixel (pure red) starts the last row.
    float topLeft[3];
    std::memcpy(topLeft, bytes.data() + header.size() + 3 * 12, 12);
    EXPECT_EQ(topLeft[0], 1.0f);
    EXPECT_EQ(topLeft[1], 0.0f);
}

TEST_F(ImageIoTest, PfmReadsBigEndianGreyscaleAndScale) {
    // "Pf": one channel; positive scale: big-endian, and |scale| multiplies the values.
    std::string pfm = "Pf\n2 1\n2.0\n";
    for (float v : {0.25f, 3.0f}) {
        uint32_t bits;
        std::memcpy(&bits, &v, 4);
        pfm += bigEndian32(bits);
    }
    writeBytes(path("grey.pfm"), pfm);
    const Image image = readImage(path("grey.pfm"));
    ASSERT_EQ(image.width(), 2);
    EXPECT_EQ(image.at(0, 0).xyz(), Vec3f(0.5f));
    EXPECT_EQ(image.at(1, 0).xyz(), Vec3f(6.0f));
}

TEST_F(ImageIoTest, ExrRoundTripWithinHalfPrecision) {
    Image image(7, 5);
    for (size_t i = 0; i < image.pixels().size(); ++i) {
        const float t = float(i) + 0.1f;
        image.pixels()[i] = {t * 0.01f, -t, t * t * 3.0f, 1.0f / t};
    }
    writeExr(path("a.exr"), image);
    const Image back = readImage(path("a.exr"));
    ASSERT_EQ(back.width(), 7);
    ASSERT_EQ(back.height(), 5);
    for (size_t i = 0; i < image.pixels().size(); ++i)
        for (int c = 0; c < 4; ++c) {
            const float expected = image.pixels()[i][c];
            // half: 11-bit significand, relative error at most 2^-11 after rounding.
            EXPECT_NEAR(back.pixels()[i][c], expected, std::abs(expected) * 4.9e-4f + 1e-7f)
                << "pixel " << i << " channel " << c;
        }
}

TEST_F(ImageIoTest, ExrClampsValuesBeyondHalfRange) {
    Image image(1, 1, {1e6f, -1e6f, 1.0f, 1.0f});
    writeExr(path("a.exr"), image);
    const Vec4f back = readImage(path("a.exr")).at(0, 0);
    EXPECT_EQ(back.x, 65504.0f);
    EXPECT_EQ(back.y, -65504.0f);
}

TEST_F(ImageIoTest, RowZeroIsTheTopInEveryFormat) {
    const Image image = testPattern(4, 3);
    for (const std::string name : {"o.png", "o.pfm", "o.exr", "O.PNG"}) {
        SCOPED_TRACE(name);
        writeImage(path(name), image, Encoding::Linear);
        const Image back = readImage(path(name), /*srgb=*/false);
        ASSERT_EQ(back.width(), 4);
        ASSERT_EQ(back.height(), 3);
        EXPECT_NEAR(back.at(0, 0).x, 1.0f, 1e-3f);
        EXPECT_NEAR(back.at(0, 0).y, 0.0f, 1e-3f);
        // Bottom-right is distinct from the top-left and from its vertical mirror.
        EXPECT_NEAR(back.at(3, 2).x, 0.75f, 2e-3f);
        EXPECT_NEAR(back.at(3, 2).y, 2.0f / 3.0f, 2e-3f);
        EXPECT_NEAR(back.at(3, 0).y, 0.0f, 2e-3f);
    }
}

TEST_F(ImageIoTest, ReadsTgaWithBottomUpOriginAndDecodesSrgb) {
    // Uncompressed true-colour TGA, 1x2, origin bottom-left: the first stored pixel is the
    // bottom one. Pixels are BGR.
    std::string tga(18, '\0');
    tga[2] = 2;                            // uncompressed true-colour
    tga[12] = 1, tga[14] = 2;              // width 1, height 2
    tga[16] = 24;                          // bits per pixel
    tga += {char(0), char(0), char(128)};  // bottom: red 128
    tga += {char(255), char(0), char(0)};  // top: blue 255
    writeBytes(path("a.tga"), tga);
    const Image image = readImage(path("a.tga"), /*srgb=*/true);
    ASSERT_EQ(image.height(), 2);
    EXPECT_EQ(image.at(0, 0).xyz(), Vec3f(0, 0, 1));
    EXPECT_NEAR(image.at(0, 1).x, srgbToLinear(128.0f / 255.0f), 1e-6f);
    EXPECT_EQ(image.at(0, 1).w, 1.0f);
}

TEST_F(ImageIoTest, ReadsRadianceHdrAsLinear) {
    // RGBE (128, 64, 32, e=129) is (1, 0.5, 0.25); flat (non-RLE) scanlines for width < 8.
    std::string hdr = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 2\n";
    hdr += {char(128), char(64), char(32), char(129)};
    hdr += {char(128), char(128), char(128), char(136)};  // 128 * 2^0 = 128
    writeBytes(path("a.hdr"), hdr);
    const Image image = readImage(path("a.hdr"), /*srgb=*/true);
    ASSERT_EQ(image.width(), 2);
    EXPECT_EQ(image.at(0, 0).xyz(), Vec3f(1.0f, 0.5f, 0.25f));
    EXPECT_EQ(image.at(1, 0).xyz(), Vec3f(128.0f));
}

TEST_F(ImageIoTest, Reads16BitPng) {
    // 2x1 RGBA, 16 bits per channel, big-endian samples.
    const uint16_t samples[8] = {0, 65535, 32768, 65535, 65535, 1000, 0, 16384};
    std::string row(1, '\0');  // filter: none
    for (uint16_t s : samples) row += {char(s >> 8), char(s & 0xff)};
    writeBytes(path("a.png"), makePng(2, 1, 16, 6, row));
    const Image raw = readImage(path("a.png"), /*srgb=*/false);
    ASSERT_EQ(raw.width(), 2);
    EXPECT_FLOAT_EQ(raw.at(0, 0).y, 1.0f);
    EXPECT_FLOAT_EQ(raw.at(0, 0).z, 32768.0f / 65535.0f);
    EXPECT_FLOAT_EQ(raw.at(1, 0).y, 1000.0f / 65535.0f);
    EXPECT_FLOAT_EQ(raw.at(1, 0).w, 16384.0f / 65535.0f);
    const Image decoded = readImage(path("a.png"), /*srgb=*/true);
    EXPECT_NEAR(decoded.at(0, 0).z, srgbToLinear(32768.0f / 65535.0f), 1e-6f);
    EXPECT_FLOAT_EQ(decoded.at(1, 0).w, 16384.0f / 65535.0f);  // alpha stays linear
}

TEST_F(ImageIoTest, DecodeImageFromMemoryMatchesFile) {
    const Image image = testPattern(3, 3);
    writePng(path("a.png"), image, Encoding::Linear);
    const std::string bytes = readBytes(path("a.png"));
    const Image decoded = decodeImage(reinterpret_cast<const unsigned char*>(bytes.data()),
                                      bytes.size(), "buffer view 3", false);
    EXPECT_EQ(encode8(decoded, Encoding::Linear), encode8(image, Encoding::Linear));
    const std::string message = errorOf([&] {
        decodeImage(reinterpret_cast<const unsigned char*>(bytes.data()), 20, "buffer view 3",
                    false);
    });
    EXPECT_TRUE(contains(message, "buffer view 3")) << message;
}

// stb_image decodes more formats than Lucerna reads; those are refused by name. A 16-bit PNM
// (maxval > 255) was read as 16-bit from stb's 8-bit buffer: twice its size (found by fuzzing).
TEST_F(ImageIoTest, FormatsBeyondTheDocumentedOnesAreRefusedByName) {
    const struct {
        std::string bytes, format;
    } cases[] = {{"P6 1 9 3043\n" + std::string(54, 'x'), "PNM"},
                 {"P3\n1 1\n255\n0 0 0\n", "PNM"},
                 {"GIF89a" + std::string(40, '\0'), "GIF"},
                 {"8BPS" + std::string(40, '\0'), "PSD"}};
    for (const auto& c : cases) {
        const std::string message = errorOf([&] {
            decodeImage(reinterpret_cast<const unsigned char*>(c.bytes.data()), c.bytes.size(),
                        "tex.img", false);
        });
        EXPECT_TRUE(contains(message, "tex.img")) << message;
        EXPECT_TRUE(contains(message, c.format + " images are not read")) << message;
    }
}

// ---------------------------------------------------------------------------------------------
// Writers: errors and atomicity

TEST_F(ImageIoTest, UnknownExtensionListsTheValidOnes) {
    const std::string message = errorOf([&] { writeImage(path("a.jpg"), testPattern(2, 2)); });
    EXPECT_TRUE(contains(message, ".png")) << message;
    EXPECT_TRUE(contains(message, ".pfm")) << message;
    EXPECT_TRUE(contains(message, ".exr")) << message;
    EXPECT_TRUE(contains(message, "a.jpg")) << message;
    errorOf([&] { writeImage(path("noextension"), testPattern(2, 2)); });
    EXPECT_TRUE(filesIn(dir_).empty());
}

TEST_F(ImageIoTest, WriteIntoMissingFolderFailsAndCreatesNothing) {
    const std::string target = path("missing/sub/a.png");
    const std::string message = errorOf([&] { writePng(target, testPattern(2, 2)); });
    EXPECT_TRUE(contains(message, target)) << message;
    EXPECT_TRUE(contains(message, "No such file or directory")) << message;
    EXPECT_FALSE(fs::exists(path("missing")));
    EXPECT_TRUE(filesIn(dir_).empty());
}

TEST_F(ImageIoTest, FailedWritesLeaveAnExistingFileUntouched) {
    for (const std::string name : {"good.png", "good.pfm", "good.exr"}) {
        SCOPED_TRACE(name);
        writeImage(path(name), testPattern(4, 4));
        const std::string before = readBytes(path(name));
        ASSERT_FALSE(before.empty());

        Image withNan = testPattern(4, 4);
        withNan.at(2, 1).y = std::numeric_limits<float>::quiet_NaN();
        Image withInf = testPattern(4, 4);
        withInf.at(3, 3).w = std::numeric_limits<float>::infinity();
        if (name != "good.png") {
            const std::string message = errorOf([&] { writeImage(path(name), withNan); });
            EXPECT_TRUE(contains(message, name)) << message;
            EXPECT_TRUE(contains(message, "NaN")) << message;
            errorOf([&] { writeImage(path(name), withInf); });
        }
        const std::string message = errorOf([&] { writeImage(path(name), Image()); });
        EXPECT_TRUE(contains(message, "empty")) << message;
        errorOf([&] { writeImage(path(name), Image(0, 5)); });
        EXPECT_EQ(readBytes(path(name)), before);
    }
    EXPECT_EQ(filesIn(dir_), (std::set<std::string>{"good.png", "good.pfm", "good.exr"}));
}

TEST_F(ImageIoTest, PngClampsNanInsteadOfFailing) {
    Image image(1, 1, {std::numeric_limits<float>::quiet_NaN(), 2.0f, -1.0f, 1.0f});
    writePng(path("a.png"), image, Encoding::Linear);
    EXPECT_EQ(readImage(path("a.png"), false).at(0, 0).xyz(), Vec3f(0, 1, 0));
}

TEST_F(ImageIoTest, WriteFileAtomicReplacesContent) {
    writeFileAtomic(path("f.txt"), "first version, longer than the second");
    writeFileAtomic(path("f.txt"), "second");
    EXPECT_EQ(readBytes(path("f.txt")), "second");
    writeFileAtomic(path("empty.txt"), "");
    EXPECT_TRUE(fs::exists(path("empty.txt")));
    EXPECT_EQ(fs::file_size(path("empty.txt")), 0u);
    EXPECT_EQ(filesIn(dir_), (std::set<std::string>{"f.txt", "empty.txt"}));
}

TEST_F(ImageIoTest, FailedRenameRemovesTheTemporaryFile) {
    // The temporary file is written completely, then the rename over a folder fails: the
    // temporary must go and the folder must stay as it was.
    fs::create_directories(path("target"));
    writeBytes(path("target/inside.txt"), "keep");
    const std::string message = errorOf([&] { writeFileAtomic(path("target"), "data"); });
    EXPECT_TRUE(contains(message, path("target"))) << message;
    EXPECT_EQ(filesIn(dir_), (std::set<std::string>{"target"}));
    EXPECT_EQ(filesIn(path("target")), (std::set<std::string>{"inside.txt"}));
    EXPECT_TRUE(errorOf([&] { writeFileAtomic("", "x"); }).size() > 0);
}

// ---------------------------------------------------------------------------------------------
// Readers: bad input

TEST_F(ImageIoTest, MissingFileNamesTheFile) {
    const std::string message = errorOf([&] { readImage(path("nothing.png")); });
    EXPECT_TRUE(contains(message, path("nothing.png"))) << message;
    EXPECT_TRUE(contains(message, "file not found")) << message;
}

TEST_F(ImageIoTest, FolderAndEmptyFileAreErrors) {
    fs::create_directories(path("folder.png"));
    EXPECT_TRUE(contains(errorOf([&] { readImage(path("folder.png")); }), "folder.png"));
    writeBytes(path("empty.png"), "");
    const std::string message = errorOf([&] { readImage(path("empty.png")); });
    EXPECT_TRUE(contains(message, "empty.png")) << message;
    EXPECT_TRUE(contains(message, "empty")) << message;
    EXPECT_TRUE(
        contains(errorOf([&] { decodeImage(nullptr, 0, "null buffer", true); }), "null buffer"));
}

TEST_F(ImageIoTest, TruncatedPngIsAnError) {
    writePng(path("full.png"), testPattern(32, 32));
    const std::string bytes = readBytes(path("full.png"));
    for (size_t keep : {bytes.size() / 2, size_t(40), size_t(8), size_t(3)}) {
        SCOPED_TRACE(keep);
        writeBytes(path("cut.png"), bytes.substr(0, keep));
        const std::string message = errorOf([&] { readImage(path("cut.png")); });
        EXPECT_TRUE(contains(message, "cut.png")) << message;
    }
}

TEST_F(ImageIoTest, GarbageIsAnError) {
    writeBytes(path("garbage.png"), "this is not an image at all, just some text\n");
    std::string message = errorOf([&] { readImage(path("garbage.png")); });
    EXPECT_TRUE(contains(message, "garbage.png")) << message;
    EXPECT_TRUE(contains(message, "not a recognised image")) << message;

    // A PNG signature followed by noise.
    std::string noise = "\x89PNG\r\n\x1a\n";
    for (int i = 0; i < 200; ++i) noise += char((i * 73 + 11) & 0xff);
    writeBytes(path("noise.png"), noise);
    message = errorOf([&] { readImage(path("noise.png")); });
    EXPECT_TRUE(contains(message, "noise.png")) << message;
}

TEST_F(ImageIoTest, AbsurdPngSizeIsRefusedFromTheHeader) {
    writeBytes(path("wide.png"), makePng(20000, 10, 8, 6, "", /*withData=*/false));
    std::string message = errorOf([&] { readImage(path("wide.png")); });
    EXPECT_TRUE(contains(message, "wide.png")) << message;
    EXPECT_TRUE(contains(message, "20000x10")) << message;
    writeBytes(path("huge.png"), makePng(1u << 30, 1u << 30, 8, 6, "", false));
    message = errorOf([&] { readImage(path("huge.png")); });
    EXPECT_TRUE(contains(message, "huge.png")) << message;
}

TEST_F(ImageIoTest, TruncatedPfmIsAnError) {
    writePfm(path("full.pfm"), testPattern(8, 8));
    const std::string bytes = readBytes(path("full.pfm"));
    for (size_t keep : {bytes.size() - 1, bytes.size() / 2, size_t(12), size_t(7), size_t(4)}) {
        SCOPED_TRACE(keep);
        writeBytes(path("cut.pfm"), bytes.substr(0, keep));
        const std::string message = errorOf([&] { readImage(path("cut.pfm")); });
        EXPECT_TRUE(contains(message, "cut.pfm")) << message;
    }
    writeBytes(path("cut.pfm"), bytes.substr(0, bytes.size() - 1));
    EXPECT_TRUE(contains(errorOf([&] { readImage(path("cut.pfm")); }), "truncated"));
}

TEST_F(ImageIoTest, MalformedPfmHeadersAreErrors) {
    const std::string floats(64, '\0');
    const std::pair<const char*, const char*> cases[] = {
        {"PF\n100000 100000\n-1.0\n", "exceeds"},  // absurd: refused before allocating
        {"PF\n16385 1\n-1.0\n", "exceeds"},
        {"PF\n0 4\n-1.0\n", "0x4"},
        {"PF\n-3 4\n-1.0\n", "-3x4"},
        {"PF\nabc 4\n-1.0\n", "width"},
        {"PF\n2 2\n0\n", "scale"},
        {"PF\n2 2\nnan\n", "scale"},
        {"PF\n2 2\n", "scale"},
        {"PF\n99999999999999999999 1\n-1.0\n", "width"},
    };
    for (const auto& [header, expected] : cases) {
        SCOPED_TRACE(header);
        writeBytes(path("bad.pfm"), header + floats);
        const std::string message = errorOf([&] { readImage(path("bad.pfm")); });
        EXPECT_TRUE(contains(message, "bad.pfm")) << message;
        EXPECT_TRUE(contains(message, expected)) << message;
    }
}

TEST_F(ImageIoTest, PfmWithNanIsAnError) {
    std::string pfm = "PF\n1 1\n-1.0\n";
    const float values[3] = {1.0f, std::numeric_limits<float>::quiet_NaN(), 0.0f};
    pfm.append(reinterpret_cast<const char*>(values), sizeof values);
    writeBytes(path("nan.pfm"), pfm);
    const std::string message = errorOf([&] { readImage(path("nan.pfm")); });
    EXPECT_TRUE(contains(message, "nan.pfm")) << message;
    EXPECT_TRUE(contains(message, "NaN")) << message;
}

TEST_F(ImageIoTest, TruncatedOrCorruptExrIsAnError) {
    writeExr(path("full.exr"), testPattern(16, 16));
    const std::string bytes = readBytes(path("full.exr"));
    for (size_t keep : {bytes.size() - 1, bytes.size() / 2, size_t(100), size_t(4)}) {
        SCOPED_TRACE(keep);
        writeBytes(path("cut.exr"), bytes.substr(0, keep));
        const std::string message = errorOf([&] { readImage(path("cut.exr")); });
        EXPECT_TRUE(contains(message, "cut.exr")) << message;
    }
    // Magic and version, then noise.
    std::string noise = bytes.substr(0, 8);
    for (int i = 0; i < 300; ++i) noise += char((i * 151 + 7) & 0xff);
    writeBytes(path("noise.exr"), noise);
    EXPECT_TRUE(contains(errorOf([&] { readImage(path("noise.exr")); }), "noise.exr"));
}

// A header is checked before OpenEXR reads it: OpenEXR allocates an attribute's declared size
// and the line offset table of the data window before reading either, so a file of a few dozen
// bytes could claim gigabytes.
TEST_F(ImageIoTest, ExrHeaderClaimsAreCheckedAgainstTheFile) {
    auto int32 = [](int32_t v) {
        std::string b(4, '\0');
        for (int i = 0; i < 4; ++i) b[size_t(i)] = char(uint32_t(v) >> (8 * i) & 0xff);
        return b;
    };
    const std::string magic = std::string("v/1\x01", 4) + int32(2);
    auto attribute = [&](const std::string& name, const std::string& type, int32_t bytes) {
        return name + '\0' + type + '\0' + int32(bytes);
    };
    writeBytes(path("big-attribute.exr"), magic + attribute("comments", "string", 1 << 30) + "x");
    std::string message = errorOf([&] { readImage(path("big-attribute.exr")); });
    EXPECT_TRUE(contains(message, "big-attribute.exr")) << message;
    EXPECT_TRUE(contains(message, "'comments' claims 1073741824 bytes, 1 remain")) << message;

    const std::string window = int32(0) + int32(0) + int32(1 << 30) + int32(1 << 30);
    writeBytes(path("big-window.exr"),
               magic + attribute("dataWindow", "box2i", 16) + window + std::string(1, '\0'));
    message = errorOf([&] { readImage(path("big-window.exr")); });
    EXPECT_TRUE(contains(message, "big-window.exr: image too large: 1073741825x1073741825"))
        << message;

    // A preview claiming 65535² texels (16 GiB) in 8 bytes; a box2i whose size field says 4.
    writeBytes(path("preview.exr"), magic + attribute("preview", "preview", 8) + int32(65535) +
                                        int32(65535) + std::string(1, '\0'));
    message = errorOf([&] { readImage(path("preview.exr")); });
    EXPECT_TRUE(contains(message, "attribute 'preview' (preview, 8 bytes): the preview's size"))
        << message;
    writeBytes(path("short-box.exr"),
               magic + attribute("dataWindow", "box2i", 4) + int32(0) + std::string(1, '\0'));
    message = errorOf([&] { readImage(path("short-box.exr")); });
    EXPECT_TRUE(contains(message, "attribute 'dataWindow' (box2i, 4 bytes): the type takes 16"))
        << message;
    // A string vector whose one string claims 2 GiB.
    writeBytes(path("strings.exr"), magic + attribute("names", "stringvector", 6) +
                                        int32(0x7fffffff) + "ab" + std::string(1, '\0'));
    message = errorOf([&] { readImage(path("strings.exr")); });
    EXPECT_TRUE(contains(message, "a string runs past the attribute's end")) << message;

    // A multi-part file (version flag 0x1000): the second part's header is checked too.
    const std::string parts = std::string("v/1\x01", 4) + int32(2 | 0x1000);
    writeBytes(path("parts.exr"), parts + attribute("name", "string", 1) + "a" + '\0' +
                                      attribute("comments", "string", 1 << 30) + "x");
    message = errorOf([&] { readImage(path("parts.exr")); });
    EXPECT_TRUE(contains(message, "'comments' claims 1073741824 bytes")) << message;

    writeBytes(path("no-end.exr"), magic + "channels");
    message = errorOf([&] { readImage(path("no-end.exr")); });
    EXPECT_TRUE(contains(message, "truncated or malformed EXR header")) << message;
}

// ---------------------------------------------------------------------------------------------
// Golden comparison

// Saves and clears LUCERNA_APPROVE (tools/approve-goldens may be running us) and removes the
// temporary golden this test made in the source tree's golden folder.
class GoldenTest : public ::testing::Test {
protected:
    void SetUp() override {
        if (const char* value = std::getenv("LUCERNA_APPROVE")) saved_ = value, hadValue_ = true;
        ::unsetenv("LUCERNA_APPROVE");
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        // Unique per process: ctest -j runs the tests of this file as parallel processes, and
        // every build tree shares the one golden folder. No subfolder, so nothing to race on.
        name_ = std::string("_image_io_test_") + info->name() + "_" + std::to_string(::getpid());
        removeGolden();
    }
    void TearDown() override {
        removeGolden();
        if (hadValue_)
            ::setenv("LUCERNA_APPROVE", saved_.c_str(), 1);
        else
            ::unsetenv("LUCERNA_APPROVE");
    }
    std::string goldenPath() const {
        return std::string(LUCERNA_GOLDEN_DIR) + "/" + name_ + ".png";
    }
    std::string actualPath() const { return testOutputPath("golden/" + name_ + ".actual.png"); }
    std::string diffPath() const { return testOutputPath("golden/" + name_ + ".diff.png"); }
    void makeGolden(const Image& image, Encoding encoding = Encoding::Linear) {
        fs::create_directories(fs::path(goldenPath()).parent_path());
        writePng(goldenPath(), image, encoding);
    }
    void removeGolden() {
        std::error_code ignored;
        fs::remove(goldenPath(), ignored);
    }

    // 16x8 with exact 8-bit values under Encoding::Linear.
    static Image reference() {
        Image image(16, 8);
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 16; ++x)
                image.at(x, y) = {float(x * 16) / 255.0f, float(y * 32) / 255.0f, 100.0f / 255.0f,
                                  1.0f};
        return image;
    }
    static void shift(Image& image, int x, int y, int channel, int steps) {
        image.at(x, y)[channel] += float(steps) / 255.0f;
    }

    std::string name_;
    std::string saved_;
    bool hadValue_ = false;
};

TEST_F(GoldenTest, IdenticalImagePasses) {
    makeGolden(reference());
    const auto result = compareWithGolden(reference(), name_, {0, 0}, Encoding::Linear);
    EXPECT_TRUE(result.passed) << result.message;
    EXPECT_FALSE(fs::exists(actualPath()));
    EXPECT_FALSE(fs::exists(diffPath()));
}

TEST_F(GoldenTest, OnePixelOverToleranceFailsAndWritesDiff) {
    makeGolden(reference());
    Image actual = reference();
    shift(actual, 5, 3, 1, 10);
    const auto result = compareWithGolden(actual, name_, {2, 0}, Encoding::Linear);
    EXPECT_FALSE(result.passed);
    EXPECT_TRUE(contains(result.message, "1 of 128 pixels")) << result.message;
    EXPECT_TRUE(contains(result.message, "worst delta 10 at (5, 3)")) << result.message;
    EXPECT_TRUE(contains(result.message, actualPath())) << result.message;
    EXPECT_TRUE(contains(result.message, diffPath())) << result.message;
    ASSERT_TRUE(fs::exists(actualPath()));
    ASSERT_TRUE(fs::exists(diffPath()));

    // The actual file holds the actual bytes; the diff marks exactly that pixel red.
    EXPECT_EQ(encode8(readImage(actualPath(), false), Encoding::Linear),
              encode8(actual, Encoding::Linear));
    const Image diff = readImage(diffPath(), false);
    ASSERT_EQ(diff.width(), 16);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x) {
            const Vec4f p = diff.at(x, y);
            const bool red = p.x > 0.5f && p.y == 0 && p.z == 0;
            EXPECT_EQ(red, x == 5 && y == 3) << x << ", " << y;
        }

    // Fixing the image makes the stale actual and diff files go away.
    EXPECT_TRUE(compareWithGolden(reference(), name_, {2, 0}, Encoding::Linear).passed);
    EXPECT_FALSE(fs::exists(diffPath()));
    EXPECT_FALSE(fs::exists(actualPath()));
}

TEST_F(GoldenTest, DifferencesWithinToleranceOrFractionPass) {
    makeGolden(reference());
    Image actual = reference();
    shift(actual, 0, 0, 0, 2);
    shift(actual, 15, 7, 2, -2);
    EXPECT_TRUE(compareWithGolden(actual, name_, {2, 0}, Encoding::Linear).passed);
    EXPECT_FALSE(compareWithGolden(actual, name_, {1, 0}, Encoding::Linear).passed);

    // Two pixels of 128 over the delta: a fraction of 2/128 allows them, 1/128 does not.
    shift(actual, 4, 4, 0, 30);
    shift(actual, 6, 6, 1, 30);
    EXPECT_TRUE(compareWithGolden(actual, name_, {2, 2.0 / 128}, Encoding::Linear).passed);
    const auto result = compareWithGolden(actual, name_, {2, 1.0 / 128}, Encoding::Linear);
    EXPECT_FALSE(result.passed);
    EXPECT_TRUE(contains(result.message, "2 of 128 pixels")) << result.message;
}

TEST_F(GoldenTest, AlphaDifferencesCount) {
    makeGolden(reference());
    Image actual = reference();
    actual.at(7, 7).w = 0.5f;
    EXPECT_FALSE(compareWithGolden(actual, name_, {2, 0}, Encoding::Linear).passed);
}

TEST_F(GoldenTest, EncodingIsPartOfTheComparison) {
    Image grey(4, 4, {0.2f, 0.2f, 0.2f, 1.0f});
    makeGolden(grey, Encoding::Srgb);
    EXPECT_TRUE(compareWithGolden(grey, name_, {0, 0}, Encoding::Srgb).passed);
    EXPECT_FALSE(compareWithGolden(grey, name_, {2, 0}, Encoding::Linear).passed);
}

TEST_F(GoldenTest, SizeMismatchFails) {
    makeGolden(reference());
    const auto result = compareWithGolden(Image(8, 8), name_, {255, 1.0}, Encoding::Linear);
    EXPECT_FALSE(result.passed);
    EXPECT_TRUE(contains(result.message, "8x8")) << result.message;
    EXPECT_TRUE(contains(result.message, "16x8")) << result.message;
    EXPECT_TRUE(fs::exists(actualPath()));
}

TEST_F(GoldenTest, MissingGoldenSaysHowToCreateIt) {
    const auto result = compareWithGolden(reference(), name_);
    EXPECT_FALSE(result.passed);
    EXPECT_TRUE(contains(result.message, goldenPath())) << result.message;
    EXPECT_TRUE(contains(result.message, "tools/approve-goldens")) << result.message;
    EXPECT_TRUE(contains(result.message, "LUCERNA_APPROVE=1")) << result.message;
    EXPECT_FALSE(fs::exists(goldenPath()));
}

TEST_F(GoldenTest, CorruptGoldenFailsWithoutThrowing) {
    fs::create_directories(fs::path(goldenPath()).parent_path());
    writeBytes(goldenPath(), "not a png");
    const auto result = compareWithGolden(reference(), name_);
    EXPECT_FALSE(result.passed);
    EXPECT_TRUE(contains(result.message, goldenPath())) << result.message;
}

TEST_F(GoldenTest, ApproveWritesTheGolden) {
    // sRGB encoding with values between steps: the stored bytes must be what encode8 makes.
    Image actual(9, 5);
    for (size_t i = 0; i < actual.pixels().size(); ++i)
        actual.pixels()[i] = {float(i) * 0.0213f, 0.37f, float(i % 3) * 0.41f, 1.0f};
    ::setenv("LUCERNA_APPROVE", "1", 1);
    auto result = compareWithGolden(actual, name_, {0, 0}, Encoding::Srgb);
    EXPECT_TRUE(result.passed) << result.message;
    EXPECT_TRUE(contains(result.message, "approved")) << result.message;
    ASSERT_TRUE(fs::exists(goldenPath()));
    EXPECT_EQ(encode8(readImage(goldenPath(), false), Encoding::Linear),
              encode8(actual, Encoding::Srgb));

    ::unsetenv("LUCERNA_APPROVE");
    result = compareWithGolden(actual, name_, {0, 0}, Encoding::Srgb);
    EXPECT_TRUE(result.passed) << result.message;
    EXPECT_FALSE(contains(result.message, "approved")) << result.message;
    // Only LUCERNA_APPROVE=1 approves.
    ::setenv("LUCERNA_APPROVE", "0", 1);
    EXPECT_FALSE(compareWithGolden(reference(), name_, {0, 0}, Encoding::Srgb).passed);
}

TEST_F(GoldenTest, ApproveReplacesADifferentGoldenButKeepsAMatchingOne) {
    makeGolden(reference());
    const std::string original = readBytes(goldenPath());
    ::setenv("LUCERNA_APPROVE", "1", 1);

    // Within tolerance: the golden file is not rewritten.
    Image close = reference();
    shift(close, 1, 1, 0, 1);
    EXPECT_TRUE(compareWithGolden(close, name_, {2, 0}, Encoding::Linear).passed);
    EXPECT_EQ(readBytes(goldenPath()), original);

    // Over tolerance: replaced.
    Image changed = reference();
    shift(changed, 1, 1, 0, 50);
    const auto result = compareWithGolden(changed, name_, {2, 0}, Encoding::Linear);
    EXPECT_TRUE(result.passed) << result.message;
    EXPECT_TRUE(contains(result.message, "approved")) << result.message;
    ::unsetenv("LUCERNA_APPROVE");
    EXPECT_TRUE(compareWithGolden(changed, name_, {0, 0}, Encoding::Linear).passed);
    EXPECT_FALSE(compareWithGolden(reference(), name_, {2, 0}, Encoding::Linear).passed);
}

TEST(TestPaths, OutputPathCreatesFoldersAndDataPathJoins) {
    const std::string file = testOutputPath("image_io/paths/nested/deeper/file.txt");
    EXPECT_TRUE(fs::is_directory(fs::path(file).parent_path()));
    EXPECT_EQ(fs::path(file).filename(), "file.txt");
    EXPECT_EQ(test::testDataPath("scenes/a.toml"),
              std::string(LUCERNA_TEST_DATA) + "/scenes/a.toml");
}

// ---------------------------------------------------------------------------------------------
// Sizes from the header, the memory budget, 8-bit textures

TEST_F(ImageIoTest, LargePngHeaderIsTooLargeNotUnknown) {
    // stb_image's own header check says "unknown image type" for this size.
    writeBytes(path("big.png"), makePng(60000, 60000, 1, 0, "", /*withData=*/false));
    const std::string message = errorOf([&] { readTexture(path("big.png"), true); });
    EXPECT_TRUE(contains(message, "big.png")) << message;
    EXPECT_TRUE(contains(message, "too large: 60000x60000")) << message;
    EXPECT_TRUE(contains(message, "16384 per side")) << message;
    EXPECT_FALSE(contains(message, "unknown")) << message;
}

TEST_F(ImageIoTest, EveryDecoderChecksTheBudgetBeforeAllocating) {
    const test::ScopedBudget small(1 << 20);  // 1 MiB
    // Headers of 2048² (16 MiB and more to decode) with no pixel data behind them: refused on
    // the header's size alone, before anything is allocated or decoded.
    std::string bmp = "BM";
    bmp.resize(54, '\0');
    bmp[10] = 54, bmp[14] = 40, bmp[19] = 8, bmp[23] = 8, bmp[26] = 1, bmp[28] = 24;
    std::string jpeg = "\xff\xd8\xff\xc0";
    jpeg += std::string{0, 17, 8, 8, 0, 8, 0, 3};
    jpeg.resize(64, '\0');
    std::string hdr = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2048 +X 2048\n";
    hdr.resize(hdr.size() + 2048 * 1100, '\0');  // long enough to pass the size check
    const std::pair<std::string, std::string> files[] = {
        {"a.png", makePng(2048, 2048, 8, 6, "", false)},
        {"a.bmp", bmp},
        {"a.jpg", jpeg},
        {"a.hdr", hdr},
        {"a.pfm", "PF\n2048 2048\n-1.0\n"},
    };
    for (const auto& [name, bytes] : files) {
        writeBytes(path(name), bytes);
        const std::string message = errorOf([&] { readTexture(path(name), true); });
        EXPECT_TRUE(contains(message, name)) << message;
        EXPECT_TRUE(contains(message, "2048×2048 image needs")) << message;
        EXPECT_TRUE(contains(message, "the budget is 1.0 MiB (--max-memory)")) << message;
    }
}

// readImage widens an 8-bit file to float RGBA, 16 bytes a texel beside the 4 of the 8-bit
// texels: the budget counts both, while readTexture keeps (and counts) the 8-bit texels alone.
TEST_F(ImageIoTest, ReadImageCountsTheFloatImageItWidensTo) {
    writePng(path("wide.png"), Image(1024, 1024), Encoding::Srgb);  // 4 MiB as 8-bit
    const test::ScopedBudget small(size_t(16) << 20);               // 20 MiB needed as float
    EXPECT_TRUE(readTexture(path("wide.png"), true).is8Bit());
    const std::string message = errorOf([&] { readImage(path("wide.png")); });
    EXPECT_TRUE(contains(message,
                         "wide.png: a 1024×1024 image needs 20.0 MiB for decoding to "
                         "float; the budget is 16.0 MiB"))
        << message;
}

TEST_F(ImageIoTest, HdrHeaderLargerThanItsFileIsRefusedBeforeDecoding) {
    // 16384² claimed by 60 bytes: at least 17 MB of run-length data are needed; refused without
    // the 4 GiB stb_image would allocate first.
    writeBytes(path("a.hdr"), "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 16384 +X 16384\n" +
                                  std::string(8, '\x02'));
    const std::string message = errorOf([&] { readTexture(path("a.hdr"), false); });
    EXPECT_TRUE(contains(message, "a.hdr")) << message;
    EXPECT_TRUE(contains(message, "truncated HDR: 16384x16384")) << message;
}

// stb_image reads past the end of a BMP, TGA or JPEG as zeros: a header alone would decode as
// a whole image (gigabytes of black from a few bytes). Each is refused below the fewest bytes
// its claimed size needs; a complete file of the same header still reads.
TEST_F(ImageIoTest, BmpTgaAndJpegShorterThanTheirHeaderClaimsAreTruncated) {
    // TGA type 2, 2×2 at 24 bits: 18 + 12 bytes.
    std::string tga(18, '\0');
    tga[2] = 2, tga[12] = 2, tga[14] = 2, tga[16] = 24;
    // BMP, 2×2 at 24 bits: 54 bytes of headers, rows of 6 bytes padded to 8.
    std::string bmp = "BM";
    bmp.resize(54, '\0');
    bmp[10] = 54, bmp[14] = 40, bmp[18] = 2, bmp[22] = 2, bmp[26] = 1, bmp[28] = 24;
    for (auto [name, header, body] : {std::tuple{"a.tga", tga, 12}, std::tuple{"a.bmp", bmp, 16}}) {
        SCOPED_TRACE(name);
        writeBytes(path(name), header + std::string(size_t(body), '\x7f'));
        EXPECT_EQ(readImage(path(name), false).width(), 2);
        writeBytes(path(name), header + std::string(size_t(body - 1), '\x7f'));
        const std::string message = errorOf([&] { readImage(path(name), false); });
        EXPECT_TRUE(contains(message, std::string(name) + ": truncated")) << message;
        EXPECT_TRUE(contains(message, "2x2 needs at least " + std::to_string(header.size() + body) +
                                          " bytes, the file has " +
                                          std::to_string(header.size() + body - 1)))
            << message;
    }
    // A BMP whose coding field is not one stb knows is read as rows all the same; a TGA
    // header cut short is read with zeros for its missing bytes.
    bmp[30] = '\x00', bmp[31] = bmp[32] = bmp[33] = '\xff';
    writeBytes(path("odd.bmp"), bmp + std::string(15, '\x7f'));
    EXPECT_TRUE(contains(errorOf([&] { readImage(path("odd.bmp"), false); }),
                         "odd.bmp: truncated BMP: 2x2 needs at least 70 bytes, the file has 69"));
    writeBytes(path("short.tga"), tga.substr(0, 17));
    EXPECT_TRUE(contains(errorOf([&] { readImage(path("short.tga"), false); }),
                         "short.tga: truncated TGA"));
    // 4096² TGA (run-length coded) and JPEG headers with nothing behind them.
    tga[2] = 10, tga[12] = 0, tga[13] = 16, tga[14] = 0, tga[15] = 16;
    writeBytes(path("rle.tga"), tga + "\x81\x01\x02\x03");
    std::string message = errorOf([&] { readImage(path("rle.tga"), false); });
    EXPECT_TRUE(contains(message, "rle.tga: truncated TGA: 4096x4096 needs at least 524306 bytes"))
        << message;
    std::string jpeg = "\xff\xd8\xff\xc0";
    jpeg += std::string{0, 11, 8, 16, 0, 16, 0, 1, 1, 0x11, 0};
    jpeg.resize(64, '\0');
    writeBytes(path("a.jpg"), jpeg);
    message = errorOf([&] { readImage(path("a.jpg"), false); });
    EXPECT_TRUE(contains(message, "a.jpg: truncated JPEG: 4096x4096 needs at least 32768 bytes"))
        << message;
}

TEST_F(ImageIoTest, EightBitFilesStayEightBitAndDecodeToTheFloats) {
    // Every byte value in colour and alpha, read as a colour map and as a linear one.
    Image pattern(256, 2);
    for (int x = 0; x < 256; ++x) {
        const float v = float(x) / 255.0f, w = float(255 - x) / 255.0f;
        pattern.at(x, 0) = {v, w, v, w};
        pattern.at(x, 1) = {w, v, w, v};
    }
    writePng(path("a.png"), pattern, Encoding::Linear);
    for (bool srgb : {true, false}) {
        const TexelImage texels = readTexture(path("a.png"), srgb);
        ASSERT_TRUE(texels.is8Bit());
        EXPECT_EQ(texels.memoryBytes(), size_t(256 * 2 * 4));
        const Image floats = readImage(path("a.png"), srgb);
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 256; ++x) {
                const Vec4f t = texels.texel(x, y), f = floats.at(x, y);
                for (int c = 0; c < 4; ++c) {
                    const float b = pattern.at(x, y)[c];
                    const float expected = srgb && c < 3 ? srgbToLinear(b) : b;
                    EXPECT_EQ(t[c], expected) << x << "," << y << " channel " << c;
                    EXPECT_EQ(f[c], expected);
                }
            }
    }
    // Float formats stay float.
    writePfm(path("a.pfm"), pattern);
    EXPECT_FALSE(readTexture(path("a.pfm"), true).is8Bit());
}

}  // namespace
}  // namespace lucerna
