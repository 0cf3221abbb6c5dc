// Image files: PNG (stb_image_write), PFM (by hand), OpenEXR (OpenEXR 3.1), and reading of
// PNG, JPEG, TGA, BMP, HDR (stb_image), PFM and EXR into linear float RGBA.
//
// Contracts
// - Every writer encodes the whole file in memory and hands it to writeFileAtomic (temporary
//   file beside the target, fsync, rename), so a failed write leaves neither a partial file nor
//   a damaged old one. EXR goes through an in-memory Imf::OStream for the same reason.
// - Float writers (PFM, EXR) refuse images with NaN or infinity: the renderer guarantees finite
//   images, so a non-finite value is a bug to surface, not to store. PNG clamps (encode8).
// - Readers never trust a header: sizes are checked against kMaxSide / kMaxPixels before any
//   pixel buffer is allocated (stb: stbi_info first), truncated data is an error, and every
//   error names the file. Float formats with NaN or infinity are refused on read as well.
// - The format is chosen by the file's magic bytes, never by its extension.
// - Row 0 is the top row everywhere; PFM stores rows bottom first and is flipped here.
//
// PFM is written by hand because no packaged library reads or writes it and it is a 3-line
// header plus raw floats ("PF\n<w> <h>\n<scale>\n", scale < 0 means little-endian).
#include "io/image_io.h"
#include "io/loader_util.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <OpenEXR/Iex.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfRgbaFile.h>
#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>
#include <system_error>

#include "core/error.h"
#include "core/memory_budget.h"

namespace lucerna {

namespace {

// The little-endian unsigned fields of a file header at p (BMP, TGA, GIF, EXR).
uint32_t le16At(const unsigned char* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8;
}
uint32_t le32At(const unsigned char* p) {
    return le16At(p) | le16At(p + 2) << 16;
}

// Largest image we read or write: 16384 per side and 2^28 pixels (4 GiB as float RGBA).
// Anything bigger in a header is treated as hostile and refused before allocating.
constexpr int kMaxSide = 16384;
constexpr int64_t kMaxPixels = int64_t(1) << 28;
// Largest finite half float; EXR values beyond it are clamped instead of becoming infinity.
constexpr float kHalfMax = 65504.0f;

std::string errnoMessage(int error) {
    return std::generic_category().message(error);
}

void checkSize(const std::string& name, int64_t width, int64_t height) {
    if (width <= 0 || height <= 0)
        fail("{}: invalid image size {}x{} (zero or negative)", name, width, height);
    if (width > kMaxSide || height > kMaxSide || width * height > kMaxPixels)
        fail("{}: image too large: {}x{} exceeds the limit ({} per side, {} pixels)", name, width,
             height, kMaxSide, kMaxPixels);
}

void checkWritable(const std::string& path, const Image& image, bool needFinite) {
    if (image.empty())
        fail("{}: cannot write an empty image ({}x{})", path, image.width(), image.height());
    checkSize(path, image.width(), image.height());
    if (needFinite && !image.allFinite())
        fail(
            "{}: image contains NaN or infinite values; refusing to write them to a float "
            "format (a renderer bug to fix, not to store)",
            path);
}

// ---------------------------------------------------------------------------------------------
// Writers

void appendToString(void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), size_t(size));
}

void putFloatLE(std::string& out, float v) {
    uint32_t bits = std::bit_cast<uint32_t>(v);
    if constexpr (std::endian::native == std::endian::big) bits = __builtin_bswap32(bits);
    char bytes[4];
    std::memcpy(bytes, &bits, 4);
    out.append(bytes, 4);
}

// OpenEXR output into memory, so the file can then be written atomically.
class MemoryOStream final : public Imf::OStream {
public:
    explicit MemoryOStream(const std::string& name) : Imf::OStream(name.c_str()) {}
    void write(const char c[], int n) override {
        if (pos_ + size_t(n) > bytes_.size()) bytes_.resize(pos_ + size_t(n));
        std::memcpy(bytes_.data() + pos_, c, size_t(n));
        pos_ += size_t(n);
    }
    uint64_t tellp() override { return pos_; }
    void seekp(uint64_t pos) override { pos_ = size_t(pos); }
    std::string& bytes() { return bytes_; }

private:
    std::string bytes_;
    size_t pos_ = 0;
};

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

// ---------------------------------------------------------------------------------------------
// Readers

bool isPfm(const unsigned char* data, size_t size) {
    return size >= 3 && data[0] == 'P' && (data[1] == 'F' || data[1] == 'f') &&
           std::isspace(data[2]);
}

bool isExr(const unsigned char* data, size_t size) {
    return size >= 4 && data[0] == 0x76 && data[1] == 0x2f && data[2] == 0x31 && data[3] == 0x01;
}

Image decodePfm(const unsigned char* data, size_t size, const std::string& name) {
    // Header: magic, width, height, scale, separated by whitespace; one whitespace byte ends it.
    size_t pos = 2;
    auto token = [&](const char* what) {
        while (pos < size && std::isspace(data[pos])) ++pos;
        size_t begin = pos;
        while (pos < size && !std::isspace(data[pos]) && pos - begin < 32) ++pos;
        if (pos == begin || pos >= size || !std::isspace(data[pos]))
            fail("{}: malformed PFM header (bad or missing {})", name, what);
        return std::string_view(reinterpret_cast<const char*>(data) + begin, pos - begin);
    };
    auto parseInt = [&](std::string_view text, const char* what) {
        int64_t value = 0;
        auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (ec != std::errc() || end != text.data() + text.size())
            fail("{}: malformed PFM header ({} '{}' is not an integer)", name, what, text);
        return value;
    };
    const bool colour = data[1] == 'F';
    const int64_t width = parseInt(token("width"), "width");
    const int64_t height = parseInt(token("height"), "height");
    const std::string_view scaleText = token("scale");
    float scale = 0;
    auto [end, ec] = std::from_chars(scaleText.data(), scaleText.data() + scaleText.size(), scale);
    if (ec != std::errc() || end != scaleText.data() + scaleText.size() || scale == 0 ||
        !std::isfinite(scale))
        fail("{}: malformed PFM header (scale '{}' must be a non-zero number)", name, scaleText);
    ++pos;  // the single whitespace byte after the scale
    checkSize(name, width, height);
    memory::check(memory::mul(memory::mul(size_t(width), size_t(height)), sizeof(Vec4f)),
                  fmt::format("{}: a {}×{} image", name, width, height), "decoding");

    const int channels = colour ? 3 : 1;
    const size_t needed = size_t(width) * size_t(height) * size_t(channels) * 4;
    if (size - pos < needed)
        fail("{}: truncated PFM: {}x{} needs {} bytes of pixel data, the file has {}", name, width,
             height, needed, size - pos);

    const bool bigEndian = scale > 0;
    const float factor = std::abs(scale);  // pbrt's convention: |scale| multiplies the data
    Image image{int(width), int(height)};
    const unsigned char* p = data + pos;
    for (int64_t fileRow = 0; fileRow < height; ++fileRow) {
        const int y = int(height - 1 - fileRow);  // bottom row first in the file
        for (int x = 0; x < int(width); ++x) {
            float rgb[3];
            for (int c = 0; c < channels; ++c, p += 4) {
                uint32_t bits;
                std::memcpy(&bits, p, 4);
                if ((std::endian::native == std::endian::big) != bigEndian)
                    bits = __builtin_bswap32(bits);
                rgb[c] = std::bit_cast<float>(bits) * factor;
                if (!std::isfinite(rgb[c]))
                    fail("{}: PFM contains a NaN or infinite value at pixel ({}, {})", name, x, y);
            }
            if (!colour) rgb[1] = rgb[2] = rgb[0];
            image.at(x, y) = {rgb[0], rgb[1], rgb[2], 1.0f};
        }
    }
    return image;
}

// OpenEXR input from memory; read past the end throws, as Imf::StdIFStream does.
class MemoryIStream final : public Imf::IStream {
public:
    MemoryIStream(const std::string& name, const unsigned char* data, size_t size)
        : Imf::IStream(name.c_str()), data_(reinterpret_cast<const char*>(data)), size_(size) {}
    bool read(char c[], int n) override {
        if (n < 0 || pos_ > size_ || size_t(n) > size_ - pos_)
            throw Iex::InputExc("unexpected end of file");
        std::memcpy(c, data_ + pos_, size_t(n));
        pos_ += size_t(n);
        return pos_ < size_;
    }
    uint64_t tellg() override { return pos_; }
    void seekg(uint64_t pos) override { pos_ = size_t(std::min<uint64_t>(pos, size_ + 1)); }

private:
    const char* data_;
    size_t size_;
    size_t pos_ = 0;
};

// The bytes OpenEXR's reader of an attribute type consumes whatever the attribute's size field
// says, for the types of fixed layout (OpenEXR file layout, "Predefined Attribute Types"); 0 for
// the others.
size_t exrFixedBytes(std::string_view type) {
    static constexpr std::pair<std::string_view, size_t> kFixed[] = {
        {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
        {"compression", 1}, {"double", 8},   {"envmap", 1},
        {"float", 4},       {"int", 4},      {"keycode", 28},
        {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
        {"m44f", 64},       {"m44d", 128},   {"rational", 8},
        {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
        {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
        {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1}};
    for (const auto& [name, bytes] : kFixed)
        if (name == type) return bytes;
    return 0;
}

// Walks the attributes of an EXR file's headers (name, type name, a 4-byte size, the value:
// OpenEXR file layout, "Header") before OpenEXR parses it. OpenEXR allocates what a header
// claims before it reads it (an unknown attribute's size, a preview's width × height, each
// string of a string vector, the line offset table of the data window's height) and reads a
// typed attribute by its own layout, not by its size field; so a file of a few dozen bytes could
// claim gigabytes. Refused here: an attribute larger than the rest of the file, a typed value
// whose size field disagrees with its layout (the two parsers would part ways), a preview or
// string larger than its attribute, a data window beyond the size limit.
void checkExrHeader(const unsigned char* data, size_t size, const std::string& name) {
    size_t pos = 8;  // magic number and version field
    auto text = [&](size_t& at, size_t end, const char* what) {
        const size_t begin = at;
        while (at < end && data[at] != 0 && at - begin < 256) ++at;
        if (at >= end || data[at] != 0)
            fail("{}: truncated or malformed EXR header (an attribute's {})", name, what);
        return std::string_view(reinterpret_cast<const char*>(data) + begin, at++ - begin);
    };
    auto int32At = [&](size_t at) { return int32_t(le32At(data + at)); };
    // A multi-part file (version flag bit 12) has a header per part, each ended by an empty
    // name, and an empty header after the last.
    const bool multiPart = size > 5 && (data[5] & 0x10) != 0;
    while (true) {
        const std::string_view key = text(pos, size, "name");
        if (key.empty()) {  // the end of a header
            if (!multiPart || (pos < size && data[pos] == 0)) return;
            continue;
        }
        const std::string attribute = loader::printable(key);
        const std::string_view type = text(pos, size, "type");
        if (size - pos < 4) fail("{}: truncated EXR header (attribute '{}')", name, attribute);
        const int32_t bytes = int32At(pos);
        pos += 4;
        if (bytes < 0 || size_t(bytes) > size - pos)
            fail("{}: truncated or malformed EXR header: attribute '{}' claims {} bytes, {} remain",
                 name, attribute, bytes, size - pos);
        const size_t end = pos + size_t(bytes);
        auto malformed = [&](const std::string& why) {
            fail("{}: malformed EXR header: attribute '{}' ({}, {} bytes): {}", name, attribute,
                 loader::printable(type), bytes, why);
        };
        if (const size_t fixed = exrFixedBytes(type); fixed != 0 && size_t(bytes) != fixed)
            malformed(fmt::format("the type takes {} bytes", fixed));
        if (type == "chlist") {  // channels: a name, 16 bytes, ...; an empty name ends the list
            size_t at = pos;
            while (!text(at, end, "channel name").empty()) at += 16;
            if (at != end) malformed("the channel list does not end where the attribute does");
        } else if (type == "preview") {  // width, height, then 4 bytes a texel
            const uint64_t texels =
                bytes >= 8 ? uint64_t(uint32_t(int32At(pos))) * uint32_t(int32At(pos + 4)) : 0;
            if (bytes < 8 || 8 + 4 * texels != uint64_t(bytes))
                malformed("the preview's size does not match its texels");
        } else if (type == "stringvector") {  // strings, each a 4-byte length and its bytes
            for (size_t at = pos; at < end;) {
                const int32_t length = end - at >= 4 ? int32At(at) : -1;
                if (length < 0 || size_t(length) > end - at - 4)
                    malformed("a string runs past the attribute's end");
                at += 4 + size_t(length);
            }
        } else if (key == "dataWindow" && type == "box2i") {
            const int64_t width = int64_t(int32At(pos + 8)) - int32At(pos) + 1;
            const int64_t height = int64_t(int32At(pos + 12)) - int32At(pos + 4) + 1;
            checkSize(name, width, height);
        }
        pos = end;
    }
}

Image decodeExr(const unsigned char* data, size_t size, const std::string& name) {
    checkExrHeader(data, size, name);
    try {
        MemoryIStream stream(name, data, size);
        Imf::RgbaInputFile file(stream);
        const Imath::Box2i window = file.dataWindow();
        const int64_t width = int64_t(window.max.x) - window.min.x + 1;
        const int64_t height = int64_t(window.max.y) - window.min.y + 1;
        checkSize(name, width, height);
        memory::check(memory::mul(memory::mul(size_t(width), size_t(height)),
                                  sizeof(Imf::Rgba) + sizeof(Vec4f)),
                      fmt::format("{}: a {}×{} image", name, width, height), "decoding");

        std::vector<Imf::Rgba> pixels(size_t(width) * size_t(height));
        // OpenEXR addresses the buffer with absolute data-window coordinates, so it gets the
        // address of pixel (0, 0); computed on integers, where wrapping around is defined.
        const uintptr_t offset = (uintptr_t(int64_t(window.min.x)) +
                                  uintptr_t(int64_t(window.min.y)) * uintptr_t(width)) *
                                 sizeof(Imf::Rgba);
        auto* origin =
            reinterpret_cast<Imf::Rgba*>(reinterpret_cast<uintptr_t>(pixels.data()) - offset);
        file.setFrameBuffer(origin, 1, size_t(width));
        file.readPixels(window.min.y, window.max.y);

        Image image{int(width), int(height)};
        for (size_t i = 0; i < pixels.size(); ++i) {
            const Imf::Rgba& p = pixels[i];
            Vec4f v{float(p.r), float(p.g), float(p.b), float(p.a)};
            if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z) ||
                !std::isfinite(v.w))
                fail("{}: EXR contains a NaN or infinite value at pixel ({}, {})", name,
                     i % size_t(width), i / size_t(width));
            image.pixels()[i] = v;
        }
        return image;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        fail("{}: cannot read EXR: {}", name, e.what());
    }
}

// For messages only: stb does not say which decoder it picked.
const char* formatName(const unsigned char* data, size_t size) {
    auto starts = [&](std::string_view magic) {
        return size >= magic.size() && std::memcmp(data, magic.data(), magic.size()) == 0;
    };
    if (starts("\x89PNG\r\n\x1a\n")) return "PNG";
    if (starts("\xff\xd8")) return "JPEG";
    if (starts("BM")) return "BMP";
    if (starts("#?")) return "HDR";
    return "image";
}

// The formats stb_image decodes beyond those Lucerna reads (PNM, PSD, GIF, Softimage PIC), by
// their magic bytes; nullptr for any other data. They are refused: Lucerna documents and tests
// the others only, and Debian's stb returns 8-bit pixels for a PNM with maxval > 255 while
// saying it is 16-bit (read as 16-bit, twice the buffer).
const char* unreadFormat(const unsigned char* data, size_t size) {
    auto starts = [&](std::string_view magic) {
        return size >= magic.size() && std::memcmp(data, magic.data(), magic.size()) == 0;
    };
    if (size >= 2 && data[0] == 'P' && data[1] >= '1' && data[1] <= '7') return "PNM";
    if (starts("8BPS")) return "PSD";
    if (starts("GIF8")) return "GIF";
    if (starts("\x53\x80\xf6\x34")) return "Softimage PIC";
    return nullptr;
}

// The size a PNG, JPEG, BMP, GIF or Radiance HDR header claims, read here because stb_image's
// own header check refuses large sizes with the reason of the last format it tried ("unknown
// image type"); nullopt for other formats and headers too short to say.
struct HeaderSize {
    int64_t width = 0, height = 0;
    int bytesPerChannel = 1;  // as stb_image decodes it: 2 for 16-bit PNG, 4 (float) for HDR
};
std::optional<HeaderSize> headerSize(const unsigned char* data, size_t size) {
    auto be16 = [&](size_t i) { return int64_t(data[i]) << 8 | data[i + 1]; };
    auto be32 = [&](size_t i) { return be16(i) << 16 | be16(i + 2); };
    auto le16 = [&](size_t i) { return int64_t(le16At(data + i)); };
    auto le32s = [&](size_t i) { return int64_t(int32_t(le32At(data + i))); };
    auto starts = [&](std::string_view magic) {
        return size >= magic.size() && std::memcmp(data, magic.data(), magic.size()) == 0;
    };
    if (starts("\x89PNG\r\n\x1a\n") && size >= 25 && std::memcmp(data + 12, "IHDR", 4) == 0)
        return HeaderSize{be32(16), be32(20), data[24] == 16 ? 2 : 1};
    if (starts("GIF8") && size >= 10) return HeaderSize{le16(6), le16(8)};
    if (starts("BM") && size >= 26) return HeaderSize{le32s(18), std::abs(le32s(22))};
    if (starts("\xff\xd8")) {
        // Markers up to the first start-of-frame (SOF0..SOF15 but DHT, JPG, DAC).
        size_t pos = 2;
        while (pos + 4 <= size && data[pos] == 0xff) {
            const int marker = data[pos + 1];
            if (marker == 0xff) {
                ++pos;  // fill byte
                continue;
            }
            const size_t length = size_t(be16(pos + 2));
            if (marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 &&
                marker != 0xcc) {
                if (pos + 9 > size) return std::nullopt;
                return HeaderSize{be16(pos + 7), be16(pos + 5)};
            }
            if (length < 2) return std::nullopt;
            pos += 2 + length;
        }
        return std::nullopt;
    }
    if (starts("#?")) {
        // Header lines up to an empty one, then "-Y H +X W" (stb reads only that orientation).
        const std::string_view text(reinterpret_cast<const char*>(data),
                                    std::min<size_t>(size, 4096));
        const size_t blank = text.find("\n\n");
        if (blank == std::string_view::npos) return std::nullopt;
        const std::string_view line = text.substr(blank + 2);
        int64_t h = 0, w = 0;
        if (!line.starts_with("-Y ")) return std::nullopt;
        const char* p = line.data() + 3;
        const char* end = line.data() + line.size();
        auto [p2, e1] = std::from_chars(p, end, h);
        if (e1 != std::errc() || std::string_view(p2, size_t(end - p2)).substr(0, 4) != " +X ")
            return std::nullopt;
        auto [p3, e2] = std::from_chars(p2 + 4, end, w);
        if (e2 != std::errc()) return std::nullopt;
        return HeaderSize{w, h, 4};
    }
    return std::nullopt;
}

// The fewest bytes a file of `format` that claims width × height can have, or 0 where the
// format has no useful bound. stb_image reads past the end of a BMP, TGA or JPEG as zeros and
// returns an image, so without this a 22-byte TGA header decodes as gigabytes of black.
//   - Radiance HDR: each scanline of width 8 … 32767 is run-length coded per channel (a 4-byte
//     header, then runs of at most 127 texels in 2 bytes, for each of 4 channels); other widths
//     are flat (4 bytes a texel).
//   - BMP (stb reads every coding but run-length as rows, and the OS/2 header too): the pixel
//     data's offset, then rows of bits per pixel × width, padded to 4 bytes.
//   - TGA: the 18-byte header (stb reads a shorter file's missing bytes as 0), the image ID,
//     the colour map, then the pixels: flat for types 1..3, for the run-length types 9..11 at
//     least one packet (1 byte and one pixel) per 128.
//   - JPEG: at least one bit for each 8×8 block of the first component (its DC code).
size_t minimumFileBytes(std::string_view format, const unsigned char* data, size_t size,
                        int64_t width, int64_t height) {
    const size_t w = size_t(width), h = size_t(height), pixels = memory::mul(w, h);
    auto le16 = [&](size_t i) { return size_t(le16At(data + i)); };
    auto le32 = [&](size_t i) { return size_t(le32At(data + i)); };
    if (format == "HDR") {
        const size_t line = w >= 8 && w < 32768 ? 4 + 4 * 2 * ((w + 126) / 127) : 4 * w;
        return memory::mul(line, h);
    }
    if (format == "BMP" && size >= 26) {
        // The OS/2 header (12 bytes) has its bits per pixel at 24; the others at 28, with the
        // coding at 30: stb refuses run-length coding (1, 2) and reads any other as rows.
        const bool os2 = le32(14) == 12;
        if (!os2 && (size < 34 || le32(30) == 1 || le32(30) == 2)) return 0;
        const size_t bits = os2 ? le16(24) : le16(28);
        const size_t row = memory::mul((memory::mul(w, bits) + 31) / 32, 4);
        return memory::add(le32(10), memory::mul(row, h));
    }
    if (format == "TGA" && size < 18) return 18;  // stb reads the missing header bytes as 0
    if (format == "TGA") {
        const int type = data[2];
        const size_t pixelBytes = (size_t(data[16]) + 7) / 8;
        const size_t colourMap = data[1] == 1 ? le16(5) * ((size_t(data[7]) + 7) / 8) : 0;
        const size_t body = type >= 9 ? memory::mul((pixels + 127) / 128, 1 + pixelBytes)
                                      : memory::mul(pixels, pixelBytes);
        return memory::add(18 + size_t(data[0]) + colourMap, body);
    }
    if (format == "JPEG") return ((w + 7) / 8) * ((h + 7) / 8) / 8;
    return 0;
}

// Bytes the decode of a width × height image allocates at its peak: stb's RGBA buffer (1 byte
// per channel, 2 for 16-bit, 4 for HDR) plus, where the texels end as float, the float image.
size_t decodeBytes(int64_t width, int64_t height, int bytesPerChannel) {
    const size_t texels = memory::mul(size_t(width), size_t(height));
    const size_t stb = memory::mul(texels, size_t(4 * bytesPerChannel));
    return bytesPerChannel == 1 ? stb : memory::add(stb, memory::mul(texels, sizeof(Vec4f)));
}

void checkDecode(const std::string& name, int64_t width, int64_t height, int bytesPerChannel) {
    memory::check(decodeBytes(width, height, bytesPerChannel),
                  fmt::format("{}: a {}×{} image", name, width, height), "decoding");
}

TexelImage decodeStb(const unsigned char* data, size_t size, const std::string& name, bool srgb) {
    if (size > size_t(std::numeric_limits<int>::max()))
        fail("{}: file too large to decode ({} bytes)", name, size);
    if (const char* other = unreadFormat(data, size))
        fail("{}: {} images are not read (expected PNG, JPEG, TGA, BMP, HDR, PFM or EXR)", name,
             other);
    // PNG chunks: stb grows its buffer for the image data to each chunk's declared length
    // before reading it, so a 77-byte file claiming a 1.2 GB chunk allocated 2 GB. Every chunk
    // must fit in the file (length, type, data, CRC).
    if (size >= 8 && std::memcmp(data, "\x89PNG\r\n\x1a\n", 8) == 0)
        for (size_t at = 8; at + 8 <= size;) {
            const size_t length = size_t(data[at]) << 24 | size_t(data[at + 1]) << 16 |
                                  size_t(data[at + 2]) << 8 | data[at + 3];
            if (length > size - at - 8)
                fail("{}: truncated or malformed PNG: a chunk claims {} bytes, {} remain", name,
                     length, size - at - 8);
            at += 12 + length;
        }
    if (const std::optional<HeaderSize> header = headerSize(data, size)) {
        checkSize(name, header->width, header->height);
        checkDecode(name, header->width, header->height, header->bytesPerChannel);
    }
    const int length = int(size);
    int width = 0, height = 0, channels = 0;
    if (!stbi_info_from_memory(data, length, &width, &height, &channels))
        fail(
            "{}: not a recognised image (PNG, JPEG, TGA, BMP, HDR, PFM or EXR) or corrupt "
            "{} header (stb_image: {})",
            name, formatName(data, size), stbi_failure_reason());
    checkSize(name, width, height);
    // stb tries TGA last: a recognised file without another format's magic bytes is one.
    const std::string_view format =
        std::string_view(formatName(data, size)) == "image" ? "TGA" : formatName(data, size);
    if (const size_t needed = minimumFileBytes(format, data, size, width, height); size < needed)
        fail("{}: truncated {}: {}x{} needs at least {} bytes, the file has {}", name, format,
             width, height, needed, size);

    int w = 0, h = 0, n = 0;
    // stbi_info and the decoder parse the same header; check anyway before copying w*h pixels.
    auto checkDecoded = [&](void* pixels) {
        if (!pixels)
            fail("{}: corrupt or truncated {} (stb_image: {})", name, formatName(data, size),
                 stbi_failure_reason());
        if (w != width || h != height) {
            stbi_image_free(pixels);
            fail("{}: decoder reported {}x{} after a header of {}x{}", name, w, h, width, height);
        }
    };
    // The float image that stb's decoded `pixels` (bytesPerChannel each) are copied into; out of
    // memory frees them and names the file and the size.
    auto floatImage = [&](void* pixels, int bytesPerChannel) {
        try {
            return Image(width, height);
        } catch (const std::bad_alloc&) {
            stbi_image_free(pixels);
            fail("out of memory allocating {} for {}: a {}×{} image",
                 memory::formatBytes(decodeBytes(width, height, bytesPerChannel)), name, width,
                 height);
        }
    };
    // stb pads to 4 channels: grey is replicated into RGB, missing alpha is opaque.
    if (stbi_is_hdr_from_memory(data, length)) {
        // Radiance HDR: linear already; no sRGB decoding whatever `srgb` says.
        checkDecode(name, width, height, 4);
        float* pixels = stbi_loadf_from_memory(data, length, &w, &h, &n, 4);
        checkDecoded(pixels);
        Image image = floatImage(pixels, 4);
        auto& out = image.pixels();
        bool finite = true;
        for (size_t i = 0; i < out.size(); ++i) {
            out[i] = {pixels[4 * i], pixels[4 * i + 1], pixels[4 * i + 2], pixels[4 * i + 3]};
            finite = finite && std::isfinite(out[i].x) && std::isfinite(out[i].y) &&
                     std::isfinite(out[i].z);
        }
        stbi_image_free(pixels);
        if (!finite) fail("{}: HDR contains NaN or infinite values", name);
        return image;
    }
    if (stbi_is_16_bit_from_memory(data, length) &&
        std::string_view(formatName(data, size)) == "PNG") {
        checkDecode(name, width, height, 2);
        stbi_us* pixels = stbi_load_16_from_memory(data, length, &w, &h, &n, 4);
        checkDecoded(pixels);
        Image image = floatImage(pixels, 2);
        auto colour = [srgb](stbi_us v) {
            const float f = float(v) / 65535.0f;
            return srgb ? srgbToLinear(f) : f;
        };
        auto& out = image.pixels();
        for (size_t i = 0; i < out.size(); ++i) {
            const stbi_us* p = pixels + 4 * i;
            out[i] = {colour(p[0]), colour(p[1]), colour(p[2]), float(p[3]) / 65535.0f};
        }
        stbi_image_free(pixels);
        return image;
    }
    // 8 bits a channel: kept as stb decoded them, rows turned bottom first in place (the
    // sampler's order); colour channels decode through decodeTable8 when read.
    checkDecode(name, width, height, 1);
    stbi_uc* pixels = stbi_load_from_memory(data, length, &w, &h, &n, 4);
    checkDecoded(pixels);
    std::shared_ptr<const uint8_t> owned(
        pixels, [](const uint8_t* p) { stbi_image_free(const_cast<uint8_t*>(p)); });
    const size_t row = size_t(width) * 4;
    for (int y = 0; y < height / 2; ++y)
        std::swap_ranges(pixels + size_t(y) * row, pixels + size_t(y + 1) * row,
                         pixels + size_t(height - 1 - y) * row);
    return TexelImage::fromRgba8(width, height, std::move(owned),
                                 srgb ? Encoding::Srgb : Encoding::Linear);
}

// ---------------------------------------------------------------------------------------------
// Temporary files and signals
//
// A temporary file exists between its creation and its rename. A SIGINT, SIGTERM or SIGHUP that
// would end the process in that window (its disposition is the default) first removes every
// temporary file being written, then ends the process with the signal's default action, so the
// exit status still says which signal it was. Signals with a handler of their own (SDL's in the
// viewer) or ignored are left alone: the write then completes. The handler touches only
// async-signal-safe calls (unlink, sigaction, raise) and a fixed table of lock-free slots.

constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP};
constexpr size_t kTempSlots = 16;
constexpr size_t kTempPathBytes = 4096;

struct TempSlot {
    std::atomic<int> state{0};  // 0 free, 1 being filled, 2 a file to remove on a signal
    char path[kTempPathBytes];
};
TempSlot gTempSlots[kTempSlots];

std::mutex gHandlerMutex;  // guards the counts and saved actions below, never the handler
int gWritesInFlight = 0;
struct sigaction gPreviousAction[std::size(kCleanupSignals)];
bool gInstalled[std::size(kCleanupSignals)] = {};

void removeTempFilesAndReraise(int signal) {
    for (TempSlot& slot : gTempSlots)
        if (slot.state.load(std::memory_order_acquire) == 2) ::unlink(slot.path);
    struct sigaction action {};
    action.sa_handler = SIG_DFL;
    sigemptyset(&action.sa_mask);
    ::sigaction(signal, &action, nullptr);
    ::raise(signal);  // delivered when the handler returns (the signal is blocked in it)
}

void (*gBeforeRenameHook)() = nullptr;

// Blocks the cleanup signals for its lifetime (so a file is never created unregistered).
class BlockCleanupSignals {
public:
    BlockCleanupSignals() {
        sigset_t set;
        sigemptyset(&set);
        for (int sig : kCleanupSignals) sigaddset(&set, sig);
        ::pthread_sigmask(SIG_BLOCK, &set, &old_);
    }
    ~BlockCleanupSignals() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }

private:
    sigset_t old_;
};

// Registers one temporary file with the signal handler for its lifetime.
class TempFileRegistration {
public:
    explicit TempFileRegistration(const std::string& path) {
        {
            const std::lock_guard lock(gHandlerMutex);
            if (gWritesInFlight++ == 0) {
                for (size_t i = 0; i < std::size(kCleanupSignals); ++i) {
                    struct sigaction current {};
                    ::sigaction(kCleanupSignals[i], nullptr, &current);
                    gInstalled[i] =
                        !(current.sa_flags & SA_SIGINFO) && current.sa_handler == SIG_DFL;
                    if (!gInstalled[i]) continue;
                    struct sigaction action {};
                    action.sa_handler = removeTempFilesAndReraise;
                    sigemptyset(&action.sa_mask);
                    for (int sig : kCleanupSignals) sigaddset(&action.sa_mask, sig);
                    ::sigaction(kCleanupSignals[i], &action, &gPreviousAction[i]);
                }
            }
        }
        if (path.size() >= kTempPathBytes) return;  // not removable on a signal; still atomic
        for (TempSlot& s : gTempSlots) {
            int expected = 0;
            if (!s.state.compare_exchange_strong(expected, 1)) continue;
            std::memcpy(s.path, path.c_str(), path.size() + 1);
            s.state.store(2, std::memory_order_release);
            slot_ = &s;
            break;
        }
    }
    ~TempFileRegistration() {
        if (slot_) slot_->state.store(0, std::memory_order_release);
        const std::lock_guard lock(gHandlerMutex);
        if (--gWritesInFlight == 0)
            for (size_t i = 0; i < std::size(kCleanupSignals); ++i)
                if (gInstalled[i]) ::sigaction(kCleanupSignals[i], &gPreviousAction[i], nullptr);
    }
    TempFileRegistration(const TempFileRegistration&) = delete;
    TempFileRegistration& operator=(const TempFileRegistration&) = delete;

private:
    TempSlot* slot_ = nullptr;
};

}  // namespace

void setBeforeRenameHookForTests(void (*hook)()) {
    gBeforeRenameHook = hook;
}

const char* writableImageExtensions() {
    return ".png, .pfm or .exr";
}

bool isWritableImagePath(const std::string& path) {
    const std::string ext = lowerExtension(path);
    return ext == ".png" || ext == ".pfm" || ext == ".exr";
}

void checkOutputFolder(const std::string& path) {
    namespace fs = std::filesystem;
    if (path.empty()) fail("cannot write a file with an empty path");
    std::error_code error;
    if (fs::is_directory(path, error)) fail("{}: is a folder, expected a file name in it", path);
    const fs::path parent = fs::path(path).parent_path();
    const std::string folder = parent.empty() ? "." : parent.string();
    const fs::file_status status = fs::status(folder, error);
    if (!fs::exists(status)) fail("{}: cannot write: the folder '{}' does not exist", path, folder);
    if (!fs::is_directory(status)) fail("{}: cannot write: '{}' is not a folder", path, folder);
    if (::access(folder.c_str(), W_OK | X_OK) != 0)
        fail("{}: cannot write: the folder '{}' is not writable ({})", path, folder,
             errnoMessage(errno));
}

void writeFileAtomic(const std::string& path, const std::string& bytes) {
    if (path.empty()) fail("cannot write a file with an empty path");
    // pid + counter makes the name unique between processes and threads; O_EXCL guards the
    // rest (a stale file left by a crashed process with a recycled pid).
    static std::atomic<unsigned> counter{0};
    std::string temp;
    int fd = -1;
    std::optional<TempFileRegistration> registration;
    {
        // Created and registered with the cleanup signals blocked: no moment where a signal
        // leaves the file behind.
        const BlockCleanupSignals blocked;
        for (int attempt = 0; fd < 0; ++attempt) {
            temp = fmt::format("{}.tmp.{}.{}", path, ::getpid(), counter++);
            fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
            if (fd < 0 && (errno != EEXIST || attempt == 16))
                fail("{}: cannot write: {} (creating temporary file)", path, errnoMessage(errno));
        }
        registration.emplace(temp);
    }

    // The first step that fails, and its errno; later steps are skipped.
    const char* step = nullptr;
    int error = 0;
    auto failed = [&](const char* what, int code) {
        if (step) return;
        step = what;
        error = code;
    };
    size_t done = 0;
    while (done < bytes.size()) {
        ssize_t n =
            ::write(fd, bytes.data() + done, std::min(bytes.size() - done, size_t(1) << 30));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            failed("writing", n < 0 ? errno : EIO);
            break;
        }
        done += size_t(n);
    }
    if (!step && ::fsync(fd) != 0) failed("flushing", errno);
    if (::close(fd) != 0) failed("closing", errno);
    if (!step && gBeforeRenameHook) gBeforeRenameHook();
    if (!step && std::rename(temp.c_str(), path.c_str()) != 0) failed("renaming", errno);
    if (step) {
        ::unlink(temp.c_str());
        fail("{}: cannot write: {} ({} temporary file)", path, errnoMessage(error), step);
    }

    // Make the rename itself durable; best effort, the file is complete either way.
    std::string folder = std::filesystem::path(path).parent_path().string();
    int dir = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir >= 0) {
        ::fsync(dir);
        ::close(dir);
    }
}

// The CRC of a PNG chunk (ISO/IEC 15948 Annex D: CRC-32, polynomial 0xedb88320) over its type
// and data.
uint32_t pngCrc(std::string_view bytes) {
    static const std::array<uint32_t, 256> kTable = [] {
        std::array<uint32_t, 256> t{};
        for (uint32_t n = 0; n < 256; ++n) {
            uint32_t c = n;
            for (int k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
            t[n] = c;
        }
        return t;
    }();
    uint32_t c = 0xffffffffu;
    for (const char b : bytes) c = kTable[(c ^ uint8_t(b)) & 0xff] ^ (c >> 8);
    return c ^ 0xffffffffu;
}

std::string bigEndian32(uint32_t v) {
    return std::string{char(v >> 24), char(v >> 16 & 0xff), char(v >> 8 & 0xff), char(v & 0xff)};
}

// A chunk: its data's length, its type, the data and the CRC.
std::string pngChunk(std::string_view type, std::string_view data) {
    const std::string body = std::string(type) + std::string(data);
    return bigEndian32(uint32_t(data.size())) + body + bigEndian32(pngCrc(body));
}

void writePngBytes(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba,
                   Encoding encoding) {
    if (width <= 0 || height <= 0 || rgba.size() != size_t(width) * size_t(height) * 4)
        fail("{}: cannot write {} bytes as a {}x{} RGBA image", path, rgba.size(), width, height);
    checkSize(path, width, height);
    std::string png;
    png.reserve(rgba.size() / 2 + 1024);
    if (!stbi_write_png_to_func(appendToString, &png, width, height, 4, rgba.data(), width * 4))
        fail("{}: PNG encoding failed", path);
    // After the signature (8 bytes) and IHDR (4 + 4 + 13 + 4): how the bytes are encoded, so a
    // viewer shows a linear file as linear. sRGB: the sRGB chunk (perceptual intent) with the
    // gAMA its specification pairs with it (1/2.2 as 45455); linear: gAMA 1.0 (100000).
    const std::string tags = encoding == Encoding::Srgb ? pngChunk("sRGB", std::string(1, '\0')) +
                                                              pngChunk("gAMA", bigEndian32(45455))
                                                        : pngChunk("gAMA", bigEndian32(100000));
    png.insert(33, tags);
    writeFileAtomic(path, png);
}

void writePng(const std::string& path, const Image& image, Encoding encoding) {
    checkWritable(path, image, false);
    writePngBytes(path, image.width(), image.height(), encode8(image, encoding), encoding);
}

void writePfm(const std::string& path, const Image& image) {
    checkWritable(path, image, true);
    std::string pfm = fmt::format("PF\n{} {}\n-1.0\n", image.width(), image.height());
    pfm.reserve(pfm.size() + image.pixels().size() * 12);
    for (int y = image.height() - 1; y >= 0; --y)  // bottom row first
        for (int x = 0; x < image.width(); ++x) {
            const Vec4f& p = image.at(x, y);
            putFloatLE(pfm, p.x);
            putFloatLE(pfm, p.y);
            putFloatLE(pfm, p.z);
        }
    writeFileAtomic(path, pfm);
}

void writeExr(const std::string& path, const Image& image) {
    checkWritable(path, image, true);
    std::vector<Imf::Rgba> pixels(image.pixels().size());
    auto toHalf = [](float v) { return half(std::clamp(v, -kHalfMax, kHalfMax)); };
    for (size_t i = 0; i < pixels.size(); ++i) {
        const Vec4f& p = image.pixels()[i];
        pixels[i] = Imf::Rgba(toHalf(p.x), toHalf(p.y), toHalf(p.z), toHalf(p.w));
    }
    MemoryOStream stream(path);
    try {
        Imf::Header header(image.width(), image.height());
        header.compression() = Imf::ZIP_COMPRESSION;
        Imf::RgbaOutputFile file(stream, header, Imf::WRITE_RGBA);
        file.setFrameBuffer(pixels.data(), 1, size_t(image.width()));
        file.writePixels(image.height());
    } catch (const std::exception& e) {
        fail("{}: EXR encoding failed: {}", path, e.what());
    }
    writeFileAtomic(path, stream.bytes());
}

void writeImage(const std::string& path, const Image& image, Encoding encoding) {
    const std::string ext = lowerExtension(path);
    if (ext == ".png") return writePng(path, image, encoding);
    if (ext == ".pfm") return writePfm(path, image);
    if (ext == ".exr") return writeExr(path, image);
    fail("{}: unknown image extension '{}' (expected {})", path, ext, writableImageExtensions());
}

TexelImage decodeTexture(const unsigned char* data, size_t size, const std::string& name,
                         bool srgb) {
    if (!data || size == 0) fail("{}: empty image data", name);
    if (isPfm(data, size)) return decodePfm(data, size, name);
    if (isExr(data, size)) return decodeExr(data, size, name);
    return decodeStb(data, size, name, srgb);
}

TexelImage readTexture(const std::string& path, bool srgb) {
    const std::string bytes = loader::readWholeFile(path);
    if (bytes.empty()) fail("{}: empty file", path);
    return decodeTexture(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), path,
                         srgb);
}

namespace {

// Texels as float RGBA (readImage's result). An 8-bit decode is widened, which is checked
// against the budget first: the float image (16 bytes a texel) and the 8-bit texels it is made
// from (4) are held together.
Image floatsOf(TexelImage texels, const std::string& name) {
    if (!texels.is8Bit()) return std::move(texels.floats());
    const size_t pixels = memory::mul(size_t(texels.width()), size_t(texels.height()));
    memory::check(memory::mul(pixels, 4 + sizeof(Vec4f)),
                  fmt::format("{}: a {}×{} image", name, texels.width(), texels.height()),
                  "decoding to float");
    return texels.toImage();
}

}  // namespace

Image decodeImage(const unsigned char* data, size_t size, const std::string& name, bool srgb) {
    return floatsOf(decodeTexture(data, size, name, srgb), name);
}

Image readImage(const std::string& path, bool srgb) {
    return floatsOf(readTexture(path, srgb), path);
}

}  // namespace lucerna
