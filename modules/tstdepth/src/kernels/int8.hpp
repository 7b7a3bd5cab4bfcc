// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_INT8_HPP
#define OPENCV_TSTDEPTH_KERNELS_INT8_HPP

// The int8 GEMM of the 1x1 and im2col convolutions on AVX512-VNNI (vpdpbusd: four u8 x s8
// products summed into each int32 lane, four times float32's multiply-adds per instruction), and
// the quantisation it reads: weights symmetric int8 per output row, activations symmetric int8 at
// one scale per tensor, stored offset by 128 as vpdpbusd's unsigned operand.
//
// CV_EXPORTS: the unit tests call these directly, and OpenCV's own build hides what is not exported
#include <opencv2/core/cvdef.h>

#include "pointwise_conv.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cv { namespace tstdepth { namespace kernels {

//! A rows x K weight matrix quantised per row for gemmInt8Vnni.
struct Int8Weights
{
    int rows = 0, K = 0;
    int K4 = 0;  //!< K rounded up to a multiple of 4: each row holds K4 values, zeros after K
    std::vector<int8_t> q;  //!< rows x K4 row-major: q = round(W / scale), |q| <= 127
    std::vector<float> scale;  //!< per row: max |W[row]| / 127 (1 for a row of zeros)
    std::vector<int32_t> rowSum;  //!< per row: the sum of its q (the kernel removes 128 x it)
};

//! W (rows x K row-major) quantised per row, rounding to nearest (ties to even).
CV_EXPORTS Int8Weights quantizeWeightsInt8(const float* W, int rows, int K);

//! The u8 code of activation x at scale 1 / invScale: clamp(round(x * invScale), -127, 127) + 128.
CV_EXPORTS uint8_t quantizeActivationU8(float x, float invScale);

/** X (K rows of `columns` values, row k at X + k * ldx) as u8 codes at `scale`, interleaved by
 *  four rows as vpdpbusd reads them: code (k, n) at packed[((k / 4) * columns + n) * 4 + k % 4].
 *  The rows from K up to the next multiple of 4 hold 128 (zero). packed holds
 *  ((K + 3) / 4) * columns * 4 bytes. */
CV_EXPORTS void packActivationsU8(const float* X, size_t ldx, int K, int columns, float scale,
                                  uint8_t* packed);
//! packActivationsU8 in plain C++, one code at a time (quantizeActivationU8): the reference.
CV_EXPORTS void packActivationsU8Reference(const float* X, size_t ldx, int K, int columns, float scale,
                                           uint8_t* packed);
//! packActivationsU8 in AVX-512 (16 columns x 4 rows per store); call only when useVnniKernels().
CV_EXPORTS void packActivationsU8Vnni(const float* X, size_t ldx, int K, int columns, float scale,
                                      uint8_t* packed);

/** For the rows o = row0 .. row0 + rows - 1 of W, i = o - row0:
 *  out[i][n] = act(W.scale[o] * xScale * sum_k W.q[o][k] (x[k][n] - 128) + bias[i] + residual[i][n])
 *  for the activation codes x of packActivationsU8 (at scale xScale); row i of out at out + i * ldo,
 *  of residual at residual + i * residualStride. bias and residual may be null. Integer sums are
 *  exact; the epilogue is float32. Single-threaded; call only when useVnniKernels(). */
CV_EXPORTS void gemmInt8Vnni(const Int8Weights& W, int row0, int rows, const uint8_t* packedX, int columns,
                             float xScale, const float* bias, const float* residual, size_t residualStride,
                             float* out, size_t ldo, Activation act);

//! max |X[k][n]| over K rows of `columns` (row k at X + k * ldx), in AVX-512: the dynamic scale
//! of pointwiseConvBlock's int8 path. NaN when a value is NaN; call only when useVnniKernels().
CV_EXPORTS float maxAbsVnni(const float* X, size_t ldx, int K, int columns);

//! Whether gemmInt8Vnni is built (-mavx512vnni) and runs here: the AVX-512 kernels in use and
//! the CPU has AVX512-VNNI (cv::checkHardwareSupport).
CV_EXPORTS bool useVnniKernels();

}}}  // namespace cv::tstdepth::kernels

#endif
