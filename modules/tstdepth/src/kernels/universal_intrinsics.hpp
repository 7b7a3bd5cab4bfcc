// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_UNIVERSAL_INTRINSICS_HPP
#define OPENCV_TSTDEPTH_KERNELS_UNIVERSAL_INTRINSICS_HPP

// OpenCV's universal intrinsics (cv::v_float32, vx_load, v_fma ...) at the full width this file
// is compiled for. Include it before any OpenCV header.
//
// Why: outside OpenCV's own build, <opencv2/core/hal/intrin.hpp> takes its instruction set from
// a compatibility block that knows only SSE2 and NEON, so a file compiled with -mavx2 still gets
// 128-bit vectors. Inside OpenCV's build (the in-tree module) its cv_cpu_config.h decides, and
// this header leaves everything to it. Here the compiler's own macros (__AVX2__, __FMA__ ...) are
// mapped onto OpenCV's CV_* switches, and CV_CPU_DISPATCH_MODE names intrin.hpp's namespace after
// the instruction set so that files built for different ones never share an inline function.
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
#define CV_CPU_DISPATCH_MODE TSTDEPTH_AVX2
#endif
#endif

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>

#endif
