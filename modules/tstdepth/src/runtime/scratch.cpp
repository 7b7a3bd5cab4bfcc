// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "runtime.hpp"

#include <vector>

namespace cv { namespace tstdepth { namespace runtime {

float* threadScratch(ScratchSlot slot, size_t floats)
{
    thread_local std::vector<float> buffers[(int)ScratchSlot::Count];
    std::vector<float>& b = buffers[(int)slot];
    if (b.size() < floats)
    {
        b.clear();
        b.shrink_to_fit();  // no copy of the old contents: they are scratch
        b.resize(floats);
    }
    return b.data();
}

}}}  // namespace cv::tstdepth::runtime
