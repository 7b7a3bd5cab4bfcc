// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_POINTWISE_CONV_HPP
#define OPENCV_TSTDEPTH_KERNELS_POINTWISE_CONV_HPP

namespace cv { namespace tstdepth { namespace kernels {

/** out = W * in + bias (+ residual), the 1x1 convolution of one sample as a GEMM.
 *  W: cout x cin row-major; in, out, residual: channel-major planes (cin x positions,
 *  cout x positions). bias and residual may be null. out must not alias in. Runs on Eigen's
 *  vectorised GEMM (cv::gemm is the reference BLAS on Debian, ~5 GFLOP/s), split over column
 *  blocks with cv::parallel_for_ when the product is large enough to pay for the threads. */
void pointwiseConv(const float* W, const float* bias, const float* in, const float* residual,
                   float* out, int cout, int cin, int positions);

}}} // namespace cv::tstdepth::kernels

#endif
