// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// OpenCV's CPU dispatch for the universal-intrinsics kernels, in both builds. A kernel lives in a
// `*.simd.hpp` file whose functions sit between CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN and _END; it
// is compiled once at the build's baseline (inside its `*.dispatch.cpp`, namespace cpu_baseline)
// and once per dispatched instruction set (namespace opt_AVX2, opt_AVX512_SKX), and the
// `*.dispatch.cpp` file's public function picks one at run time with TSTDEPTH_UNIVERSAL_DISPATCH.
// - In OpenCV's own build (in-tree), ocv_add_dispatched_file generates the per-instruction-set
//   files and `<name>.simd_declarations.hpp`, and cv_cpu_dispatch.h defines the namespaces.
// - Standalone, the module's CMakeLists.txt writes the same files (build/.../dispatch/), and this
//   header defines the namespaces the way cv_cpu_dispatch.h does.
// Which set runs is chosen once (universalDispatchMode, cpu_dispatch.hpp): AVX-512 where the
// AVX-512 kernels are in use (OpenCV's detection, TSTDEPTH_DISABLE_AVX512), else AVX2 where the
// CPU has AVX2 and FMA3, else the baseline.
#ifndef OPENCV_TSTDEPTH_KERNELS_KERNEL_DISPATCH_HPP
#define OPENCV_TSTDEPTH_KERNELS_KERNEL_DISPATCH_HPP

#include "cpu_dispatch.hpp"

// Which instruction sets this build compiled the `*.simd.hpp` files for, besides the baseline.
#if defined(__OPENCV_BUILD)
// (cv_cpu_config.h: the sets of CPU_DISPATCH that are not in the baseline)
#ifdef CV_CPU_DISPATCH_COMPILE_AVX2
#define TSTDEPTH_DISPATCHED_AVX2 1
#else
#define TSTDEPTH_DISPATCHED_AVX2 0
#endif
#ifdef CV_CPU_DISPATCH_COMPILE_AVX512_SKX
#define TSTDEPTH_DISPATCHED_AVX512_SKX 1
#else
#define TSTDEPTH_DISPATCHED_AVX512_SKX 0
#endif
#else
// (the standalone CMake defines these for the library where it compiles the set)
#ifndef TSTDEPTH_DISPATCHED_AVX2
#define TSTDEPTH_DISPATCHED_AVX2 0
#endif
#ifndef TSTDEPTH_DISPATCHED_AVX512_SKX
#define TSTDEPTH_DISPATCHED_AVX512_SKX 0
#endif
#endif

#if TSTDEPTH_DISPATCHED_AVX512_SKX
#define TSTDEPTH_CALL_AVX512_SKX(fn, args)                                                                   \
    if (::cv::tstdepth::kernels::universalDispatchMode() == ::cv::tstdepth::kernels::DispatchMode::AVX512)   \
        return opt_AVX512_SKX::fn args;
#else
#define TSTDEPTH_CALL_AVX512_SKX(fn, args)
#endif
#if TSTDEPTH_DISPATCHED_AVX2
#define TSTDEPTH_CALL_AVX2(fn, args)                                                                         \
    if (::cv::tstdepth::kernels::universalDispatchMode() == ::cv::tstdepth::kernels::DispatchMode::AVX2)     \
        return opt_AVX2::fn args;
#else
#define TSTDEPTH_CALL_AVX2(fn, args)
#endif

//! `return ns::fn args;` for the namespace of the instruction set universalDispatchMode() chose
//! (cpu_baseline where that set was not compiled).
#define TSTDEPTH_UNIVERSAL_DISPATCH(fn, args)                                                                \
    TSTDEPTH_CALL_AVX512_SKX(fn, args)                                                                       \
    TSTDEPTH_CALL_AVX2(fn, args)                                                                             \
    return cpu_baseline::fn args

#endif

// Outside the include guard: OpenCV's declaration helper (and ours) undefines these after each
// use, and a later `*.simd.hpp` of the same file needs them again.
// CV_CPU_OPTIMIZATION_NAMESPACE names the build's own namespace, for calls between the kernels of
// one build (unqualified, argument-dependent lookup would also find the dispatcher of that name).
#if !defined(__OPENCV_BUILD) && !defined(CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN)
#ifdef CV_CPU_DISPATCH_MODE
#define CV_CPU_OPTIMIZATION_NAMESPACE __CV_CAT(opt_, CV_CPU_DISPATCH_MODE)
#else
#define CV_CPU_OPTIMIZATION_NAMESPACE cpu_baseline
#endif
#define CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN namespace CV_CPU_OPTIMIZATION_NAMESPACE {
#define CV_CPU_OPTIMIZATION_NAMESPACE_END }
#endif
