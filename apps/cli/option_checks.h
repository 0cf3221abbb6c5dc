// Checks of command-line values that several options share: sizes and output paths. Each is
// made before any scene is loaded, so a typo never costs a render. A value that cannot be
// right (a bad size, an empty path, an extension nothing writes) is a usage error
// (CLI::ValidationError naming the flag, exit 2); a folder that does not exist or cannot be
// written is a file error (lucerna::Error naming the path, exit 1).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <utility>

namespace lucerna::cli {

// "1280x720" (or "1280X720") → (1280, 720): two decimal integers, each in
// 1..RenderSettings::kMaxDimension, nothing else (no sign, no spaces, no overflow).
std::pair<int, int> parseSize(const std::string& text, const std::string& flag);

// An image that writeImage will write: a known extension (.png, .pfm, .exr) in a folder that
// exists and is writable.
void checkImageOutput(const std::string& path, const std::string& flag);
// A PNG (the viewer's screenshots): the extension .png, in a writable folder.
void checkPngOutput(const std::string& path, const std::string& flag);
// Any other file (JSON): a non-empty name, in a writable folder.
void checkFileOutput(const std::string& path, const std::string& flag);
// A folder to write into: it exists (or, with `create`, is created now) and is writable.
void checkOutputDirectory(const std::string& path, const std::string& flag, bool create);

}  // namespace lucerna::cli
