// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_CPU_DISPATCH_HPP
#define OPENCV_TSTDEPTH_KERNELS_CPU_DISPATCH_HPP

// CV_EXPORTS: the unit tests call these directly, and OpenCV's own build hides what is not exported
#include <opencv2/core/cvdef.h>

#include "pointwise_conv.hpp"

#include <cstddef>

namespace cv { namespace tstdepth { namespace kernels {

/** Whether the kernels built for AVX-512 (the *_avx512.cpp files, compiled with -mavx512f/bw/vl/dq)
 *  exist in this build and the CPU runs them; decided once by cv::checkHardwareSupport. TSTDEPTH_DISABLE_AVX512=1
 *  in the environment turns them off (A/B timing, or a CPU that downclocks on 512-bit code). */
CV_EXPORTS bool useAvx512Kernels();

/** Whether the BF16 GEMM (gemm_bf16_avx512.cpp) is built and the CPU has AVX512-BF16 (and the
 *  AVX-512 kernels are in use: TSTDEPTH_DISABLE_AVX512=1 turns it off too). */
CV_EXPORTS bool useBf16Kernels();

//! Whether gemm_bf16_avx512.cpp was compiled with AVX512-BF16 enabled.
bool bf16KernelsBuilt();

/** pointwiseConvBlock's GEMM in BF16: Wp = packBf16Pairs(W, cout, cin) (bf16.hpp), `in` rounded
 *  to bf16 on the fly, float32 sums and epilogue. Call only when useBf16Kernels(). */
void gemmBf16Avx512(const uint32_t* Wp, const float* in, size_t inStride, float* out, size_t outStride,
                    int cout, int cin, int columns, const float* bias, const float* residual,
                    size_t residualStride, Activation act);

//! The builds of the universal-intrinsics kernels (kernel_dispatch.hpp): the baseline's, or one
//! dispatched instruction set's.
enum class DispatchMode
{
    Baseline,
    AVX2,
    AVX512
};

/** Which build of the universal-intrinsics kernels runs here, chosen once: AVX512 where that set
 *  was compiled and useAvx512Kernels(), else AVX2 where compiled and the CPU has AVX2 and FMA3
 *  (cv::checkHardwareSupport), else Baseline. */
CV_EXPORTS DispatchMode universalDispatchMode();

//! The instruction set the universal-intrinsics kernels run on here (the build universalDispatchMode
//! chose; universal_intrinsics.hpp): "AVX-512", "AVX2", "SSE2", "NEON", another SIMD, or "none".
CV_EXPORTS const char* universalIntrinsicsIsa();

//! Floats per universal-intrinsics vector there (16 for AVX-512, 8 for AVX2, 4 for SSE2 / NEON;
//! 1: none).
CV_EXPORTS int universalIntrinsicsLanes();

/** pointwiseConvBlock's GEMM, epilogue included, in OpenCV's universal intrinsics
 *  (gemm_universal.simd.hpp; the build universalDispatchMode chose): on CPUs without the AVX-512 kernels, in
 *  place of Eigen's GEMM where useUniversalGemm(). */
CV_EXPORTS void gemmUniversal(const float* W, const float* in, size_t inStride, float* out, size_t outStride,
                              int cout, int cin, int columns, const float* bias, const float* residual,
                              size_t residualStride, Activation act);

//! Whether pointwiseConvBlock runs gemmUniversal instead of Eigen's GEMM when the AVX-512 kernels
//! are off: TSTDEPTH_GEMM=universal in the environment, read once.
CV_EXPORTS bool useUniversalGemm();

/** convWinograd3x3 (winograd_conv.hpp) with AVX-512 (winograd_conv_avx512.cpp); call only when
 *  useAvx512Kernels(). */
void convWinograd3x3Avx512(const float* const* planes, int cin, int height, int width, const float* U,
                           const float* bias, int cout, float* out, Activation act);

/** convWinograd3x3 in universal intrinsics (winograd_conv_universal.simd.hpp; AVX2, SSE2 or NEON as
 *  built), the path on CPUs without the AVX-512 kernels; call only when universalKernelsBuilt(). */
CV_EXPORTS void convWinograd3x3Universal(const float* const* planes, int cin, int height, int width,
                                         const float* U, const float* bias, int cout, float* out,
                                         Activation act);

//! Whether the universal-intrinsics kernels that run here have vectors (CV_SIMD): without, the
//! *Universal kernels other than gemmUniversal (which has plain loops) say so with an error.
CV_EXPORTS bool universalKernelsBuilt();

//! Whether a vector kernel (AVX-512 here, or universal intrinsics with vectors) runs the kxk
//! convolutions' special paths, Winograd and the direct few-output one; else they take im2col.
inline bool vectorConvKernelsRun()
{
    return useAvx512Kernels() || universalKernelsBuilt();
}

//! Whether the AVX-512 files were compiled with AVX-512 enabled (says nothing of the CPU).
bool avx512KernelsBuilt();

//! pointwiseConvBlock (pointwise_conv.hpp) with AVX-512, epilogue included; call only when
//! useAvx512Kernels().
void gemmAvx512(const float* W, const float* in, size_t inStride, float* out, size_t outStride, int cout,
                int cin, int columns, const float* bias, const float* residual, size_t residualStride,
                Activation act);

//! The largest kernel the direct few-output convolutions take.
constexpr int kFewOutputsMaxK = 7;

//! Whether the direct few-output convolutions (convFewOutputsAvx512 / convFewOutputsUniversal)
//! take this convolution: stride 1, odd k <= kFewOutputsMaxK, 1 <= cout < 8.
CV_EXPORTS bool convFewOutputsApplies(int k, int stride, int cout);

/** convKxK (conv_gemm.hpp) for few output channels, directly on the input planes (no im2col, no
 *  padded copy; conv_few_outputs_avx512.cpp). AVX-512; only when useAvx512Kernels() and
 *  convFewOutputsApplies(). */
void convFewOutputsAvx512(const float* const* planes, int cin, int height, int width, int k, const float* W,
                          const float* bias, int cout, float* out, Activation act);

/** The same in universal intrinsics (conv_few_outputs_universal.simd.hpp; AVX2, SSE2 or NEON as
 *  built); only when universalKernelsBuilt() and convFewOutputsApplies(). */
CV_EXPORTS void convFewOutputsUniversal(const float* const* planes, int cin, int height, int width, int k,
                                        const float* W, const float* bias, int cout, float* out,
                                        Activation act);

/** depthwiseConvRows (depthwise_conv.hpp) with AVX-512 (16-float vectors, 8-float ones for rows
 *  under 16 outputs); call only when
 *  useAvx512Kernels(). `step` is the padded row length depthwise_conv.cpp computes. */
void depthwiseConvRowsAvx512(const float* src, size_t srcChannelStride, int srcRow0, int height, int width,
                             const float* W, const float* bias, int k, int stride, int channels, int y0,
                             int y1, float* dst, size_t dstChannelStride, Activation act, float* scratch,
                             int step);

}}}  // namespace cv::tstdepth::kernels

#endif
