// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// softmaxColumns: softmax.simd.hpp's baseline build (compiled here) or a dispatched one
// (kernel_dispatch.hpp).
#include "softmax.simd.hpp"
#include "kernels/softmax.simd_declarations.hpp"

namespace cv { namespace tstdepth { namespace kernels {

void softmaxColumns(float* m, int rows, int cols, float* work)
{
    TSTDEPTH_UNIVERSAL_DISPATCH(softmaxColumns, (m, rows, cols, work));
}

}}}  // namespace cv::tstdepth::kernels
