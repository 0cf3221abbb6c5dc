// Image files. Writers are atomic: the data goes to a temporary file beside the target
// (path.tmp.<pid>.<n>), which is renamed over it only once complete, so a failed write never
// leaves a broken file nor destroys an existing one. Every function throws Error naming the
// file and the problem. Readers detect the format from the file's first bytes, not its name,
// and refuse images over 16384 pixels a side or 2^28 pixels before allocating. The float
// formats refuse NaN and infinity on write and on read; EXR clamps to the half range ±65504.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"

namespace lucerna {

// 8-bit RGBA PNG, sRGB-encoded by default (Encoding::Linear writes the linear values), tagged
// with what it holds: an sRGB chunk, or a gamma of 1.0 for linear values.
void writePng(const std::string& path, const Image& image, Encoding encoding = Encoding::Srgb);
// 8-bit RGBA bytes (width × height × 4, top row first) as they are, tagged as `encoding` says
// they were encoded (the viewer's window as shown).
void writePngBytes(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba,
                   Encoding encoding);
// Linear float RGB: Portable Float Map (.pfm) or OpenEXR (.exr, half float, RGBA).
void writePfm(const std::string& path, const Image& image);
void writeExr(const std::string& path, const Image& image);
// Chooses by extension (.png, .pfm, .exr); throws for any other.
void writeImage(const std::string& path, const Image& image, Encoding encoding = Encoding::Srgb);

// Reads PNG, JPEG, TGA, BMP, HDR (stb_image), PFM or EXR into linear float RGBA. With
// `srgb` true, 8-bit colour channels are decoded from sRGB (colour maps); alpha never is.
Image readImage(const std::string& path, bool srgb = true);
// Decodes an image held in memory (e.g. a GLB buffer view); `name` is used in messages.
Image decodeImage(const unsigned char* data, size_t size, const std::string& name, bool srgb);

// The same, for textures: 8-bit files keep their 8-bit texels (a quarter of the float image),
// decoded through decodeTable8 when read, to the values readImage returns; the other formats
// are float. Every decoder checks the header's size against the limits above and against the
// memory budget (core/memory_budget.h) before it allocates.
TexelImage readTexture(const std::string& path, bool srgb);
TexelImage decodeTexture(const unsigned char* data, size_t size, const std::string& name,
                         bool srgb);

// Writes `bytes` to `path` atomically (temporary file in the same folder, fsync, rename).
// A SIGINT, SIGTERM or SIGHUP with its default disposition that arrives while the temporary
// file exists removes it, then ends the process with that signal as before.
void writeFileAtomic(const std::string& path, const std::string& bytes);

// The extensions writeImage accepts, for messages: ".png, .pfm or .exr".
const char* writableImageExtensions();
// Whether writeImage accepts `path`'s extension (case-insensitive).
bool isWritableImagePath(const std::string& path);
// Checks, before any work, that a file can be written at `path`: not empty, not a folder, in a
// folder that exists and is writable. Throws Error naming the path and the folder.
void checkOutputFolder(const std::string& path);

// Tests only: called between writing a temporary file and renaming it (nullptr: nothing).
void setBeforeRenameHookForTests(void (*hook)());

}  // namespace lucerna
