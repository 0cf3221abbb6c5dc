// A decoded texture image in linear float RGBA (colour maps are decoded from sRGB on load).
#pragma once

#include <string>

#include "core/image.h"

namespace lucerna {

struct Texture {
    std::string path;  // where it came from, for messages ("model.glb#image2" if embedded)
    bool srgb = true;  // whether the file's values were sRGB-encoded
    Image image;
};

}  // namespace lucerna
