// PerLight<F, N>: N values of F side by side, with the lane vocabulary of src/simd/simd.h and
// the arithmetic operators applied to each (the illumination kernel's lights, interleaved).
#pragma once

#include "simd/simd.h"

namespace lucerna::simd {

// PerLight<F, N>: one F for each of N lights (each F holding one pixel per lane). Every
// operation applies to all N and compiles to N adjacent, independent instructions. That is the
// point: the illumination kernel's chain per light is long (~140 cycles from L to the sums, most
// of it pow), and the out-of-order window fills only with work that is independent *and* close
// in program order; N lights side by side give it N chains to overlap (DESIGN §8: four lights
// interleaved). Written once, the math of fastPow and of the kernel serves F and PerLight<F, N>.
template <class F, int N>
struct PerLight {
    F v[N];
    PerLight() = default;
    explicit PerLight(const F& x) {  // the same value for every light (pixel data, constants)
        for (int j = 0; j < N; ++j) v[j] = x;
    }
};

template <class F, int N, class Op>
inline auto each(const Op& op, const PerLight<F, N>& a) {
    PerLight<decltype(op(a.v[0])), N> r;
    for (int j = 0; j < N; ++j) r.v[j] = op(a.v[j]);
    return r;
}
template <class F, class G, int N, class Op>
inline auto each(const Op& op, const PerLight<F, N>& a, const PerLight<G, N>& b) {
    PerLight<decltype(op(a.v[0], b.v[0])), N> r;
    for (int j = 0; j < N; ++j) r.v[j] = op(a.v[j], b.v[j]);
    return r;
}

// The lane vocabulary (simd.h), component by component.
template <class M, class F, int N>
inline PerLight<F, N> select(const PerLight<M, N>& m, const PerLight<F, N>& a,
                             const PerLight<F, N>& b) {
    PerLight<F, N> r;
    for (int j = 0; j < N; ++j) r.v[j] = select(m.v[j], a.v[j], b.v[j]);
    return r;
}
template <class F, int N>
inline PerLight<F, N> max(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return each([](const F& x, const F& y) { return max(x, y); }, a, b);
}
template <class F, int N>
inline PerLight<F, N> min(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return each([](const F& x, const F& y) { return min(x, y); }, a, b);
}
template <class F, int N>
inline PerLight<F, N> clamp01(const PerLight<F, N>& a) {
    return each([](const F& x) { return clamp01(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> scaleByPow2(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return each([](const F& x, const F& y) { return scaleByPow2(x, y); }, a, b);
}
template <class F, int N>
inline PerLight<F, N> fractionOf(const PerLight<F, N>& a) {
    return each([](const F& x) { return fractionOf(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> nearbyint(const PerLight<F, N>& a) {
    return each([](const F& x) { return nearbyint(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> exponentOf(const PerLight<F, N>& a) {
    return each([](const F& x) { return exponentOf(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> mantissaNear1(const PerLight<F, N>& a) {
    return each([](const F& x) { return mantissaNear1(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> exponentNear1(const PerLight<F, N>& a) {
    return each([](const F& x) { return exponentNear1(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> reciprocal(const PerLight<F, N>& a) {
    return each([](const F& x) { return reciprocal(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> rsqrt(const PerLight<F, N>& a) {
    return each([](const F& x) { return rsqrt(x); }, a);
}
template <class M, int N>
inline bool any(const PerLight<M, N>& m) {
    bool r = false;
    for (int j = 0; j < N; ++j) r = r || any(m.v[j]);
    return r;
}

// The operators the kernel and fastPow use, component by component.
template <class F, int N>
inline auto operator+(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return each([](const F& x, const F& y) { return x + y; }, a, b);
}
template <class F, int N>
inline auto operator-(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return each([](const F& x, const F& y) { return x - y; }, a, b);
}
template <class F, int N>
inline auto operator*(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return each([](const F& x, const F& y) { return x * y; }, a, b);
}
template <class F, int N>
inline auto operator<(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return each([](const F& x, const F& y) { return x < y; }, a, b);
}
template <class F, int N>
inline auto operator>(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return each([](const F& x, const F& y) { return x > y; }, a, b);
}
template <class F, int N>
inline auto operator>=(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return each([](const F& x, const F& y) { return x >= y; }, a, b);
}
template <class F, int N>
inline auto operator&&(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return each([](const F& x, const F& y) { return x && y; }, a, b);
}

}  // namespace lucerna::simd
