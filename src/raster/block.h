// Pixel layout shared by the raster core and its passes. The screen is cut into 64×64 tiles
// (one thread owns a tile), a tile into 4×4 blocks, and a block is one SIMD pack of 16 lanes
// ordered as four 2×2 quads, so that every quad's derivatives are available to a fragment
// program:
//
//   lane:  0  1 | 4  5        bit 0 = x & 1,  bit 1 = y & 1,
//          2  3 | 6  7        bit 2 = (x >> 1) & 1,  bit 3 = (y >> 1) & 1
//          -----+-----
//          8  9 |12 13
//         10 11 |14 15
//
// Buffers store each tile's 256 blocks contiguously in row-major block order, each block's 16
// values in lane order, so a block is one aligned 64-byte load.
#pragma once

#include "simd/simd.h"

namespace lucerna::raster {

inline constexpr int kTileSize = 64;  // pixels per tile side
inline constexpr int kBlockSize = 4;  // pixels per block side
inline constexpr int kBlocksPerTileSide = kTileSize / kBlockSize;
inline constexpr int kPixelsPerTile = kTileSize * kTileSize;
static_assert(simd::kLanes == kBlockSize * kBlockSize);

constexpr int laneX(int lane) {
    return (lane & 1) | ((lane >> 1) & 2);
}
constexpr int laneY(int lane) {
    return ((lane >> 1) & 1) | ((lane >> 2) & 2);
}
constexpr int laneOf(int x, int y) {
    return (x & 1) | ((y & 1) << 1) | ((x & 2) << 1) | ((y & 2) << 2);
}
// Offset of pixel (x, y) inside its tile's buffer (x, y relative to the tile origin).
constexpr int tileOffset(int x, int y) {
    return ((y >> 2) * kBlocksPerTileSide + (x >> 2)) * simd::kLanes + laneOf(x, y);
}

inline const simd::IntL& laneXs() {
    static const simd::IntL v([](auto i) { return laneX(int(i)); });
    return v;
}
inline const simd::IntL& laneYs() {
    static const simd::IntL v([](auto i) { return laneY(int(i)); });
    return v;
}

}  // namespace lucerna::raster
