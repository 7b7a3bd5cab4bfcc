// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "kernel_dispatch.hpp"

#include <opencv2/core/utility.hpp>

#include <cstdlib>

namespace cv { namespace tstdepth { namespace kernels {

bool useAvx512Kernels()
{
    static const bool use = [] {
        const char* off = std::getenv("TSTDEPTH_DISABLE_AVX512");
        if ((off && *off && *off != '0') || !avx512KernelsBuilt())
            return false;
        // OpenCV's own detection (cpuid, and its OPENCV_CPU_DISABLE list)
        return cv::checkHardwareSupport(CV_CPU_AVX_512F) && cv::checkHardwareSupport(CV_CPU_AVX_512BW) &&
               cv::checkHardwareSupport(CV_CPU_AVX_512DQ) && cv::checkHardwareSupport(CV_CPU_AVX_512VL);
    }();
    return use;
}

DispatchMode universalDispatchMode()
{
    static const DispatchMode mode = [] {
#if TSTDEPTH_DISPATCHED_AVX512_SKX
        if (useAvx512Kernels())
            return DispatchMode::AVX512;
#endif
#if TSTDEPTH_DISPATCHED_AVX2
        if (cv::checkHardwareSupport(CV_CPU_AVX2) && cv::checkHardwareSupport(CV_CPU_FMA3))
            return DispatchMode::AVX2;
#endif
        return DispatchMode::Baseline;
    }();
    return mode;
}

bool useBf16Kernels()
{
    static const bool use = [] {
        if (!useAvx512Kernels() || !bf16KernelsBuilt())
            return false;
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
        // OpenCV 4.6 does not detect AVX512-BF16: ask the compiler's cpuid helper
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx512bf16") != 0;
#else
        return false;
#endif
    }();
    return use;
}

}}}  // namespace cv::tstdepth::kernels
