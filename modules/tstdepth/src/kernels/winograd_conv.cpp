// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The parts of Winograd F(4x4, 3x3) that are not vector code: the filter transform (run once per
// layer, on any CPU), the choice of when the transform pays, and of the kernel: AVX-512
// (winograd_conv_avx512.cpp) or universal intrinsics (winograd_conv_universal.simd.hpp).
#include "winograd_conv.hpp"
#include "cpu_dispatch.hpp"

#include <opencv2/core.hpp>

#include <cstdlib>

namespace cv { namespace tstdepth { namespace kernels {

std::vector<float> winogradFilters3x3(const float* W, int cout, int cin)
{
    // G of F(4x4, 3x3) with the interpolation points 0, +-1, +-2 and infinity (Lavin & Gray 2016).
    static const double G[6][3] = {{1. / 4, 0., 0.},
                                   {-1. / 6, -1. / 6, -1. / 6},
                                   {-1. / 6, 1. / 6, -1. / 6},
                                   {1. / 24, 1. / 12, 1. / 6},
                                   {1. / 24, -1. / 12, 1. / 6},
                                   {0., 0., 1.}};
    std::vector<float> U((size_t)kWinogradPoints * cout * cin);
    const size_t pointStride = (size_t)cout * cin;
    for (int o = 0; o < cout; o++)
        for (int c = 0; c < cin; c++)
        {
            const float* g = W + ((size_t)o * cin + c) * 9;
            double Gg[6][3];  // G g
            for (int i = 0; i < 6; i++)
                for (int b = 0; b < 3; b++)
                    Gg[i][b] = G[i][0] * g[b] + G[i][1] * g[3 + b] + G[i][2] * g[6 + b];
            for (int i = 0; i < 6; i++)
                for (int j = 0; j < 6; j++)
                    U[(i * 6 + j) * pointStride + (size_t)o * cin + c] =
                        (float)(Gg[i][0] * G[j][0] + Gg[i][1] * G[j][1] + Gg[i][2] * G[j][2]);
        }
    return U;
}

bool winogradPays(int cin, int cout, int height, int width)
{
    // TSTDEPTH_DISABLE_WINOGRAD=1: im2col everywhere (A/B timing; bit-for-bit the pre-Winograd
    // numbers). Read once, like TSTDEPTH_DISABLE_AVX512.
    static const bool disabled = [] {
        const char* off = std::getenv("TSTDEPTH_DISABLE_WINOGRAD");
        return off && *off && *off != '0';
    }();
    // Measured (perf/NOTES.md change 13): 1.5-2.1x im2col from 20 tiles (15x20) up, level at 6
    // tiles (8x10); cout < 8 takes the direct kernel, which reads the input only once.
    const int tiles = ((height + 3) / 4) * ((width + 3) / 4);
    return !disabled && winogradAvailable() && cout >= 8 && cin >= 8 && tiles >= 16;
}

bool winogradAvailable()
{
    return vectorConvKernelsRun();
}

void convWinograd3x3(const float* const* planes, int cin, int height, int width, const float* U,
                     const float* bias, int cout, float* out, Activation act)
{
    if (useAvx512Kernels())
        return convWinograd3x3Avx512(planes, cin, height, width, U, bias, cout, out, act);
    if (!universalKernelsBuilt())
        CV_Error(Error::StsNotImplemented, "convWinograd3x3: this build has neither AVX-512 nor universal "
                                           "intrinsics; take convKxK's im2col path (winogradPays is false)");
    convWinograd3x3Universal(planes, cin, height, width, U, bias, cout, out, act);
}

}}}  // namespace cv::tstdepth::kernels
