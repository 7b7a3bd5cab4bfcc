// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// convWinograd3x3Universal: winograd_conv_universal.simd.hpp's baseline build (compiled here) or a
// dispatched one (kernel_dispatch.hpp).
#include "winograd_conv_universal.simd.hpp"
#include "kernels/winograd_conv_universal.simd_declarations.hpp"

namespace cv { namespace tstdepth { namespace kernels {

void convWinograd3x3Universal(const float* const* planes, int cin, int height, int width, const float* U,
                              const float* bias, int cout, float* out, Activation act)
{
    TSTDEPTH_UNIVERSAL_DISPATCH(convWinograd3x3Universal,
                                (planes, cin, height, width, U, bias, cout, out, act));
}

}}}  // namespace cv::tstdepth::kernels
