// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_AVX512_UTIL_HPP
#define OPENCV_TSTDEPTH_KERNELS_AVX512_UTIL_HPP

// Small inline pieces the *_avx512.cpp kernels share: lane masks at row edges and the activation
// epilogue (include only from files compiled with AVX-512).
#include "pointwise_conv.hpp"

#include <immintrin.h>
#include <algorithm>

namespace cv { namespace tstdepth { namespace kernels {

//! The lanes l of a 16-float vector at position x with 0 <= x + l < width (a row's edges).
inline __mmask16 lanesInside(int x, int width)
{
    const int lo = std::max(0, -x), hi = std::min(16, width - x);
    return hi <= lo ? (__mmask16)0 : (__mmask16)(((1u << hi) - 1u) & ~((1u << lo) - 1u));
}

//! The first n lanes (none for n <= 0, all for n >= 16).
inline __mmask16 firstLanes(int n)
{
    return lanesInside(0, n);
}

//! `act` applied to 16 floats (ReLU: max(v, 0); ReLU6: min(max(v, 0), 6)).
inline __m512 activate(__m512 v, Activation act)
{
    if (act != Activation::None)
        v = _mm512_max_ps(v, _mm512_setzero_ps());
    if (act == Activation::ReLU6)
        v = _mm512_min_ps(v, _mm512_set1_ps(6.f));
    return v;
}

}}}  // namespace cv::tstdepth::kernels

#endif
