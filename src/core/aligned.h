// std::vector storage aligned to a cache line (64 bytes), so SIMD kernels may use aligned loads.
// Blocks of 2 MiB or more are aligned to 2 MiB and advised as transparent huge pages: frame
// buffers are touched once per frame, and on a virtual machine 4 KiB page faults on 20 MB cost
// tens of milliseconds where huge pages cost almost nothing.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace lucerna {

template <class T, size_t Alignment = 64>
struct AlignedAllocator {
    using value_type = T;
    static constexpr size_t kHugePage = size_t(1) << 21;
    template <class U>
    struct rebind {
        using other = AlignedAllocator<U, Alignment>;
    };
    AlignedAllocator() = default;
    template <class U>
    AlignedAllocator(const AlignedAllocator<U, Alignment>&) {}

    T* allocate(size_t n) {
        const size_t bytes = n * sizeof(T);
        if (bytes >= kHugePage) {
            size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
            void* p = ::operator new(rounded, std::align_val_t(kHugePage));
#if defined(__linux__) && defined(MADV_HUGEPAGE)
            madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure changes nothing
#endif
            return static_cast<T*>(p);
        }
        return static_cast<T*>(::operator new(bytes, std::align_val_t(Alignment)));
    }
    void deallocate(T* p, size_t n) {
        const size_t bytes = n * sizeof(T);
        if (bytes >= kHugePage)
            ::operator delete(p, std::align_val_t(kHugePage));
        else
            ::operator delete(p, std::align_val_t(Alignment));
    }
    template <class U>
    bool operator==(const AlignedAllocator<U, Alignment>&) const {
        return true;
    }
};

template <class T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;

}  // namespace lucerna
