// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// convFewOutputsUniversal: conv_few_outputs_universal.simd.hpp's baseline build (compiled here) or
// a dispatched one (kernel_dispatch.hpp); and which convolutions the direct kernels take.
#include "conv_few_outputs_universal.simd.hpp"
#include "kernels/conv_few_outputs_universal.simd_declarations.hpp"

namespace cv { namespace tstdepth { namespace kernels {

bool convFewOutputsApplies(int k, int stride, int cout)
{
    return stride == 1 && k % 2 == 1 && k <= kFewOutputsMaxK && cout >= 1 && cout < 8;
}

void convFewOutputsUniversal(const float* const* planes, int cin, int height, int width, int k,
                             const float* W, const float* bias, int cout, float* out, Activation act)
{
    TSTDEPTH_UNIVERSAL_DISPATCH(convFewOutputsUniversal,
                                (planes, cin, height, width, k, W, bias, cout, out, act));
}

}}}  // namespace cv::tstdepth::kernels
