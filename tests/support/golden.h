// Golden-image comparison for tests: compare a rendered image with tests/golden/NAME.png
// within a tolerance; on failure write the actual image and a diff image under the test
// output folder and say where. `LUCERNA_APPROVE=1` (tools/approve-goldens) writes the actual
// image as the new golden instead.
#pragma once

#include <string>

#include "core/image.h"

namespace lucerna::test {

struct GoldenTolerance {
    int maxChannelDelta = 2;          // largest allowed |actual − golden| in 8-bit units
    double maxDifferingFraction = 0;  // fraction of pixels allowed to exceed maxChannelDelta
};

struct GoldenResult {
    bool passed = false;
    std::string message;  // why it failed, and the paths of the actual and diff images
};

// Compares `actual`, encoded with `encoding`, against the golden PNG `name` (no extension).
GoldenResult compareWithGolden(const Image& actual, const std::string& name,
                               GoldenTolerance tolerance = {}, Encoding encoding = Encoding::Srgb);

// Where tests may write files (created on demand).
std::string testOutputPath(const std::string& fileName);
std::string testDataPath(const std::string& fileName);

}  // namespace lucerna::test
