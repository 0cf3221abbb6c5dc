// A texture image: linear float RGBA, or the file's 8-bit RGBA decoded (from sRGB for colour
// maps) through a table when read (core/image.h, TexelImage).
#pragma once

#include <string>

#include "core/image.h"

namespace lucerna {

struct Texture {
    std::string path;  // where it came from, for messages ("model.glb#image2" if embedded)
    bool srgb = true;  // whether the file's values were sRGB-encoded
    TexelImage image;
};

}  // namespace lucerna
