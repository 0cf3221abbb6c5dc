// The memory budget: how many bytes a scene and its frame may take, checked against estimates
// BEFORE the big allocations (texture decoding, mip chains, procedural meshes, frame buffers,
// G-buffer, shadow maps), so a tiny hostile input is refused with the field, the size and the
// estimate instead of exhausting memory.
//
// Default: half of the physical memory (sysconf(_SC_PHYS_PAGES) · _SC_PAGE_SIZE), or half of
// the cgroup's memory limit when that is lower (cgroup v2 memory.max, v1
// memory.limit_in_bytes). The CLI's --max-memory SIZE sets it (0: no limit). The budget is one
// process-wide value, set once at start-up like the locale; reading it is a relaxed atomic load.
//
// The estimates are planning figures, not an allocator: they count the buffers that grow with
// the input (bytes per texel, vertex, pixel) and leave out the fixed process baseline (code,
// thread stacks, the allocator's slack). A std::bad_alloc that still happens is turned into an
// Error naming what was being allocated and its size (allocating()).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <new>
#include <string>
#include <string_view>

#include "core/error.h"

namespace lucerna::memory {

inline constexpr size_t kUnlimited = 0;

// Half of physical memory or of the cgroup limit, whichever is lower (see the top).
size_t defaultBudget();
// The budget in force: defaultBudget() until setBudget(); kUnlimited (0) means no limit.
size_t budget();
void setBudget(size_t bytes);
// Where budget() comes from, for messages: "--max-memory" or "half the physical memory; set it
// with --max-memory".
std::string budgetSource();

// "512M", "4G", "1.5GiB", "64k", "1000000" (bytes), "0" (no limit): K, M, G, T are powers of
// 1024, optionally followed by "B" or "iB". Throws Error saying what was expected.
size_t parseSize(std::string_view text);
// "12.0 GiB", "512.0 MiB", "980.0 KiB", "17 B".
std::string formatBytes(size_t bytes);

// a · b and a + b, saturating at SIZE_MAX instead of wrapping (estimates of hostile sizes).
inline size_t mul(size_t a, size_t b) {
    size_t r;
    return __builtin_mul_overflow(a, b, &r) ? std::numeric_limits<size_t>::max() : r;
}
inline size_t add(size_t a, size_t b) {
    size_t r;
    return __builtin_add_overflow(a, b, &r) ? std::numeric_limits<size_t>::max() : r;
}

// Throws Error "{what} needs {bytes}; the budget is {budget} ({source})" when `bytes` exceeds
// the budget. `what` names the input and field: "render.width × render.height = 16384×16384".
void check(size_t bytes, std::string_view what, std::string_view purpose);

// Runs `allocate()`; a std::bad_alloc from it becomes an Error naming `what` and `bytes`.
template <class Fn>
decltype(auto) allocating(std::string_view what, size_t bytes, Fn&& allocate) {
    try {
        return allocate();
    } catch (const std::bad_alloc&) {
        fail("out of memory allocating {} for {}", formatBytes(bytes), what);
    }
}

}  // namespace lucerna::memory
