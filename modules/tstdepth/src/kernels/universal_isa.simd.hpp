// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// What each build of the universal-intrinsics kernels runs on (kernel_dispatch.hpp): its
// instruction set and vector width, as the kernels of the same build see them.
#include "universal_intrinsics.hpp"
#include "kernel_dispatch.hpp"

namespace cv { namespace tstdepth { namespace kernels {
CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN

const char* universalIntrinsicsIsa();
int universalIntrinsicsLanes();

#ifndef CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

const char* universalIntrinsicsIsa()
{
#if CV_AVX512_SKX
    return "AVX-512";
#elif CV_AVX2
    return "AVX2";
#elif CV_NEON
    return "NEON";
#elif CV_SSE2
    return "SSE2";
#elif CV_SIMD
    return "other SIMD";
#else
    return "none";
#endif
}

int universalIntrinsicsLanes()
{
#if CV_SIMD
    return v_float32::nlanes;
#else
    return 1;
#endif
}

#endif  // CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

CV_CPU_OPTIMIZATION_NAMESPACE_END
}}}  // namespace cv::tstdepth::kernels
