// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// gemmUniversal: gemm_universal.simd.hpp's baseline build (compiled here) or a dispatched one
// (kernel_dispatch.hpp).
#include "gemm_universal.simd.hpp"
#include "kernels/gemm_universal.simd_declarations.hpp"

namespace cv { namespace tstdepth { namespace kernels {

void gemmUniversal(const float* W, const float* in, size_t inStride, float* out, size_t outStride, int cout,
                   int cin, int columns, const float* bias, const float* residual, size_t residualStride,
                   Activation act)
{
    TSTDEPTH_UNIVERSAL_DISPATCH(gemmUniversal, (W, in, inStride, out, outStride, cout, cin, columns, bias,
                                                residual, residualStride, act));
}

}}}  // namespace cv::tstdepth::kernels
