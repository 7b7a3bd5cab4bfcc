// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The instruction set and vector width of the universal-intrinsics build that runs here
// (universal_isa.simd.hpp, dispatched as the kernels are: kernel_dispatch.hpp).
#include "universal_isa.simd.hpp"
#include "kernels/universal_isa.simd_declarations.hpp"

namespace cv { namespace tstdepth { namespace kernels {

const char* universalIntrinsicsIsa()
{
    TSTDEPTH_UNIVERSAL_DISPATCH(universalIntrinsicsIsa, ());
}

int universalIntrinsicsLanes()
{
    TSTDEPTH_UNIVERSAL_DISPATCH(universalIntrinsicsLanes, ());
}

bool universalKernelsBuilt()
{
    return universalIntrinsicsLanes() > 1;
}

}}}  // namespace cv::tstdepth::kernels
