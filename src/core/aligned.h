// std::vector storage aligned to a cache line (64 bytes), so SIMD kernels may use aligned loads.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace lucerna {

template <class T, size_t Alignment = 64>
struct AlignedAllocator {
    using value_type = T;
    template <class U>
    struct rebind {
        using other = AlignedAllocator<U, Alignment>;
    };
    AlignedAllocator() = default;
    template <class U>
    AlignedAllocator(const AlignedAllocator<U, Alignment>&) {}
    T* allocate(size_t n) {
        return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(Alignment)));
    }
    void deallocate(T* p, size_t) { ::operator delete(p, std::align_val_t(Alignment)); }
    template <class U>
    bool operator==(const AlignedAllocator<U, Alignment>&) const { return true; }
};

template <class T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;

}  // namespace lucerna
