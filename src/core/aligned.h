// std::vector storage aligned to a cache line (64 bytes), so SIMD kernels may use aligned loads.
// Blocks of 2 MiB or more are aligned to 2 MiB and advised as transparent huge pages: frame
// buffers are touched once per frame, and on a virtual machine 4 KiB page faults on 20 MB cost
// tens of milliseconds where huge pages cost almost nothing.
// UninitVector's resize() leaves new elements default-initialised (indeterminate for floats):
// for buffers whose every element is written before it is read, it saves a pass of zeroes.
#pragma once

#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace lucerna {

template <class T, size_t Alignment = 64, bool DefaultInit = false>
struct AlignedAllocator {
    using value_type = T;
    static constexpr size_t kHugePage = size_t(1) << 21;
    template <class U>
    struct rebind {
        using other = AlignedAllocator<U, Alignment, DefaultInit>;
    };
    AlignedAllocator() = default;
    template <class U>
    AlignedAllocator(const AlignedAllocator<U, Alignment, DefaultInit>&) {}

    // resize() value-initialises (zeroes) new elements; with DefaultInit it leaves them as
    // they are. Any other construction is the usual one.
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        if constexpr (DefaultInit && sizeof...(Args) == 0)
            ::new (static_cast<void*>(p)) U;
        else
            ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }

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
    bool operator==(const AlignedAllocator<U, Alignment, DefaultInit>&) const {
        return true;
    }
};

template <class T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;
template <class T>
using UninitVector = std::vector<T, AlignedAllocator<T, 64, true>>;

}  // namespace lucerna
