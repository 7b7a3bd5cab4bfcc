// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_GEMM_AVX512_HPP
#define OPENCV_TSTDEPTH_KERNELS_GEMM_AVX512_HPP

#include <cstddef>

namespace cv { namespace tstdepth { namespace kernels {

//! Whether gemmAvx512 was built with AVX-512 (the compiler supports it); says nothing of the CPU.
bool gemmAvx512Available();

//! out = W * in (cout x cin times cin x columns, strided rows as in pointwiseConvBlock), AVX-512.
void gemmAvx512(const float* W, const float* in, size_t inStride, float* out, size_t outStride,
                int cout, int cin, int columns);

}}} // namespace cv::tstdepth::kernels

#endif
