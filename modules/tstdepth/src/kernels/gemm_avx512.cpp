// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The GEMM of pointwiseConvBlock built for AVX-512 (this file alone gets -mavx512f -mavx512bw
// -mavx512vl -mavx512dq from CMake), picked at run time by cpuid (pointwise_conv.cpp). Eigen is
// included under another namespace name so its templates instantiated here with 512-bit packets
// cannot be merged by the linker with the AVX2 instantiations of the other files.
#include "gemm_avx512.hpp"

#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#define Eigen tstdepth_eigen_avx512
#include <Eigen/Core>

namespace cv { namespace tstdepth { namespace kernels {

bool gemmAvx512Available() { return true; }

void gemmAvx512(const float* W, const float* in, size_t inStride, float* out, size_t outStride,
                int cout, int cin, int columns)
{
    using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    using Stride = Eigen::OuterStride<>;
    Eigen::Map<const RowMajor> w(W, cout, cin);
    Eigen::Map<const RowMajor, 0, Stride> x(in, cin, columns, Stride((Eigen::Index)inStride));
    Eigen::Map<RowMajor, 0, Stride> y(out, cout, columns, Stride((Eigen::Index)outStride));
    y.noalias() = w * x;
}

}}} // namespace cv::tstdepth::kernels

#else

namespace cv { namespace tstdepth { namespace kernels {

bool gemmAvx512Available() { return false; }
void gemmAvx512(const float*, const float*, size_t, float*, size_t, int, int, int) {}

}}} // namespace cv::tstdepth::kernels

#endif
