// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_POINTWISE_CONV_HPP
#define OPENCV_TSTDEPTH_KERNELS_POINTWISE_CONV_HPP

// CV_EXPORTS: the unit tests call these directly, and OpenCV's own build hides what is not exported
#include <opencv2/core/cvdef.h>

#include <cstddef>
#include <cstdint>

namespace cv { namespace tstdepth { namespace kernels {

//! The activation a kernel applies to its output (after bias and residual).
enum class Activation
{
    None,
    ReLU,
    ReLU6
};

struct Int8Weights;  // int8.hpp

/** The left-hand operand of the GEMMs (a convolution's weights, cout x K row-major) in the
 *  precision the layer computes in: float32, plus its bf16 pairs (bf16.hpp packBf16Pairs) when
 *  the layer runs at PRECISION_BF16, or its int8 rows (int8.hpp quantizeWeightsInt8) at
 *  PRECISION_INT8 (layers.hpp). With bf16 set, the GEMM rounds its right-hand operand to bfloat16
 *  too and multiplies on gemmBf16Avx512 (float32 sums); with int8 set, it quantises the right-hand
 *  operand at the block's own scale (max |x| / 127) and multiplies on gemmInt8Vnni (int32 sums).
 *  A plain pointer converts to float32 weights. */
struct GemmWeights
{
    GemmWeights(const float* w = nullptr, const uint32_t* pairs = nullptr, const Int8Weights* q = nullptr,
                int qRow = 0)
        : f32(w), bf16(pairs), int8(q), int8Row(qRow)
    {}
    //! The weights from row `row` on, for rows of K values.
    GemmWeights fromRow(size_t row, int K) const
    {
        return GemmWeights(f32 ? f32 + row * K : nullptr, bf16 ? bf16 + row * ((K + 1) / 2) : nullptr, int8,
                           int8Row + (int)row);
    }
    const float* f32;
    const uint32_t* bf16;  //!< null: not BF16
    const Int8Weights* int8;  //!< null: not int8 (all of the weights' rows; int8Row is the first used)
    int int8Row;
};

/** out = act(W * in + bias (+ residual)), the 1x1 convolution of one sample as a GEMM.
 *  W: cout x cin row-major; in, out, residual: channel-major planes (cin x positions,
 *  cout x positions). bias and residual may be null. out must not alias in or residual (it holds
 *  partial sums between chunks of the inner dimension). Runs on pointwiseConvBlock (the AVX-512
 *  micro-kernel, or Eigen's GEMM; cv::gemm is the reference BLAS on Debian, ~5 GFLOP/s), split
 *  over column blocks (over blocks of output channels where the positions are few) with
 *  parallelFor (runtime/runtime.hpp) when the product is large enough to pay for the threads. */
CV_EXPORTS void pointwiseConv(const GemmWeights& W, const float* bias, const float* in, const float* residual,
                              float* out, int cout, int cin, int positions,
                              Activation act = Activation::None);

/** The single-threaded block behind pointwiseConv, on strided operands: row c of `in` (cin rows
 *  of `columns` values) starts at in + c * inStride, row o of out at out + o * outStride (same for
 *  residual). out = act(W * in + bias + residual); bias and residual may be null. Used inside the
 *  tiles of the fused layers, which bring their own threads. */
CV_EXPORTS void pointwiseConvBlock(const GemmWeights& W, const float* bias, const float* in, size_t inStride,
                                   const float* residual, size_t residualStride, float* out, size_t outStride,
                                   int cout, int cin, int columns, Activation act = Activation::None);

}}}  // namespace cv::tstdepth::kernels

#endif
