// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_UNIVERSAL_INTRINSICS_HPP
#define OPENCV_TSTDEPTH_KERNELS_UNIVERSAL_INTRINSICS_HPP

// OpenCV's universal intrinsics (cv::v_float32, vx_load, v_fma ...) at the full width this file
// is compiled for. Include it before any OpenCV header.
//
// Why: outside OpenCV's own build, <opencv2/core/hal/intrin.hpp> takes its instruction set from
// a compatibility block that knows only SSE2 and NEON, so a file compiled with -mavx2 still gets
// 128-bit vectors. Inside OpenCV's build (the in-tree module) its cv_cpu_config.h decides, and
// this header leaves everything to it. Here the compiler's own macros (__AVX2__, __AVX512F__ ...)
// are mapped onto OpenCV's CV_* switches, and intrin.hpp's inline functions get a namespace named
// after the instruction set (CV_CPU_DISPATCH_MODE in the dispatched builds of kernel_dispatch.hpp,
// else ours), so that files built for different sets never share an inline function.
#if !defined(__OPENCV_BUILD)
#if defined(OPENCV_CORE_CVDEF_H)
#error "universal_intrinsics.hpp must come before every OpenCV header of the file"
#endif
#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define CV_SSE3 1
#define CV_SSSE3 1
#define CV_SSE4_1 1
#define CV_SSE4_2 1
#define CV_POPCNT 1
#define CV_AVX 1
#define CV_FMA3 1
#define CV_AVX2 1
#if defined(__AVX512F__) && defined(__AVX512CD__) && defined(__AVX512BW__) && defined(__AVX512DQ__) &&       \
    defined(__AVX512VL__)
#define CV_AVX_512F 1
#define CV_AVX_512CD 1
#define CV_AVX_512BW 1
#define CV_AVX_512DQ 1
#define CV_AVX_512VL 1
#define CV_AVX512_SKX 1
#define TSTDEPTH_INTRINSICS_SET AVX512_SKX
#else
#define TSTDEPTH_INTRINSICS_SET AVX2
#endif
#endif
#if defined(TSTDEPTH_INTRINSICS_SET) && !defined(CV_CPU_DISPATCH_MODE)
#define CV_CPU_OPTIMIZATION_HAL_NAMESPACE __CV_CAT(hal_tstdepth_, TSTDEPTH_INTRINSICS_SET)
#define CV_CPU_OPTIMIZATION_HAL_NAMESPACE_BEGIN                                                              \
    namespace __CV_CAT(hal_tstdepth_, TSTDEPTH_INTRINSICS_SET)                                               \
    {
#define CV_CPU_OPTIMIZATION_HAL_NAMESPACE_END }
#endif
#endif

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>

#endif
