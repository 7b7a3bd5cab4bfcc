// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_UNIVERSAL_UTIL_HPP
#define OPENCV_TSTDEPTH_KERNELS_UNIVERSAL_UTIL_HPP

// Small inline pieces the universal-intrinsics kernels share: the activation epilogue and loads /
// stores of part of a vector at a row's edge (universal intrinsics have no lane masks). Include
// after universal_intrinsics.hpp.
#include "pointwise_conv.hpp"

#include <algorithm>

namespace cv { namespace tstdepth { namespace kernels {

inline float activateScalar(float v, Activation act)
{
    if (act == Activation::ReLU)
        return std::max(v, 0.f);
    if (act == Activation::ReLU6)
        return std::min(std::max(v, 0.f), 6.f);
    return v;
}

#if CV_SIMD
constexpr int kUniversalLanes = v_float32::nlanes;

//! `act` applied to one vector (ReLU: max(v, 0); ReLU6: min(max(v, 0), 6)).
inline v_float32 activate(const v_float32& v, Activation act)
{
    if (act == Activation::ReLU)
        return v_max(v, vx_setzero_f32());
    if (act == Activation::ReLU6)
        return v_min(v_max(v, vx_setzero_f32()), vx_setall_f32(6.f));
    return v;
}

//! The floats row[x + l] for the lanes l with 0 <= x + l < width, zeros elsewhere (nothing
//! outside [0, width) is read).
inline v_float32 loadInside(const float* row, int x, int width)
{
    if (x >= 0 && x + kUniversalLanes <= width)
        return vx_load(row + x);
    float buf[kUniversalLanes];
    for (int l = 0; l < kUniversalLanes; l++)
        buf[l] = (x + l >= 0 && x + l < width) ? row[x + l] : 0.f;
    return vx_load(buf);
}

//! The first n lanes of v stored at p (all for n >= the lane count, none for n <= 0).
inline void storeFirst(float* p, const v_float32& v, int n)
{
    if (n >= kUniversalLanes)
        return v_store(p, v);
    float buf[kUniversalLanes];
    v_store(buf, v);
    std::copy(buf, buf + std::max(0, n), p);
}
#endif

}}}  // namespace cv::tstdepth::kernels

#endif
