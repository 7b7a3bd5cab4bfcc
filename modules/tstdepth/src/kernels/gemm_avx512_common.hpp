// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_GEMM_AVX512_COMMON_HPP
#define OPENCV_TSTDEPTH_KERNELS_GEMM_AVX512_COMMON_HPP

// The blocking and the epilogue shared by the float32 and the BF16 GEMM micro-kernels
// (gemm_avx512.cpp, gemm_bf16_avx512.cpp). Include only from files compiled with AVX-512.
#include "avx512_util.hpp"

#include <cstddef>

namespace cv { namespace tstdepth { namespace kernels { namespace gemm {

constexpr int kRows = 8;  //!< output channels per micro-kernel call

/** Vectors (of 16 positions) per micro-kernel call for a block of `rows` output channels: 2 where
 *  there are >= 4 channels (>= 8 independent accumulators); fewer channels (the head's 64 -> 1
 *  conv) take 4 or 8 vectors so the FMAs still have enough independent chains to hide their
 *  latency. */
constexpr int vectorsPerBlock(int rows)
{
    return rows >= 4 ? 2 : rows >= 2 ? 4 : 8;
}

//! What is applied to the sums before their only store: bias first (as the start value), then
//! residual and activation after the last chunk of the inner dimension.
struct Epilogue
{
    const float* bias;
    const float* residual;
    size_t residualStride;
    Activation act;
};

//! The start value of the accumulator of output row `row` at [x0, x0 + 16): the bias on the first
//! chunk of the inner dimension, else the partial sums C holds.
inline __m512 startValue(bool first, const Epilogue& ep, int row, const float* c, __mmask16 lanes)
{
    return first ? _mm512_set1_ps(ep.bias ? ep.bias[row] : 0.f) : _mm512_maskz_loadu_ps(lanes, c);
}

//! Stores one accumulator at c (output row `row`, columns [x0, x0 + 16)); on the last chunk with
//! the residual added and the activation applied.
inline void storeResult(__m512 v, bool last, const Epilogue& ep, int row, int x0, float* c, __mmask16 lanes)
{
    if (last)
    {
        if (ep.residual)
            v = _mm512_add_ps(v, _mm512_maskz_loadu_ps(lanes,
                                                       ep.residual + (size_t)row * ep.residualStride + x0));
        v = activate(v, ep.act);
    }
    _mm512_mask_storeu_ps(c, lanes, v);
}

}}}}  // namespace cv::tstdepth::kernels::gemm

#endif
