// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "cpu_dispatch.hpp"

#include <cstdlib>

namespace cv { namespace tstdepth { namespace kernels {

bool useAvx512Kernels()
{
    static const bool use = [] {
        const char* off = std::getenv("TSTDEPTH_DISABLE_AVX512");
        if ((off && *off && *off != '0') || !avx512KernelsBuilt())
            return false;
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
               __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw");
#else
        return false;
#endif
    }();
    return use;
}

bool useBf16Kernels()
{
    static const bool use = [] {
        if (!useAvx512Kernels() || !bf16KernelsBuilt())
            return false;
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
        return __builtin_cpu_supports("avx512bf16") != 0;
#else
        return false;
#endif
    }();
    return use;
}

}}}  // namespace cv::tstdepth::kernels
