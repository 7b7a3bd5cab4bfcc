// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "universal_intrinsics.hpp"
#include "cpu_dispatch.hpp"

namespace cv { namespace tstdepth { namespace kernels {

const char* universalIntrinsicsIsa()
{
#if CV_AVX2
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

bool universalKernelsBuilt()
{
    return CV_SIMD != 0;
}

int universalIntrinsicsLanes()
{
#if CV_SIMD
    return v_float32::nlanes;
#else
    return 1;
#endif
}

}}}  // namespace cv::tstdepth::kernels
