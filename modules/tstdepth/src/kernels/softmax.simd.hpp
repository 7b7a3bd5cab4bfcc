// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// softmaxColumns (softmax.hpp) in universal intrinsics, one build per instruction set
// (kernel_dispatch.hpp).
#include "universal_intrinsics.hpp"  // first: the build's full vector width
#include "softmax.hpp"
#include "kernel_dispatch.hpp"

#include <algorithm>

namespace cv { namespace tstdepth { namespace kernels {
CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN

void softmaxColumns(float* m, int rows, int cols, float* work);

#ifndef CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

void softmaxColumns(float* m, int rows, int cols, float* work)
{
    CV_Assert(rows > 0 && cols > 0);
    float* columnMax = work;
    float* columnScale = work + cols;
    std::copy(m, m + cols, columnMax);
    for (int j = 1; j < rows; j++)
    {
        const float* row = m + (size_t)j * cols;
        int i = 0;
#if CV_SIMD
        for (; i + v_float32::nlanes <= cols; i += v_float32::nlanes)
            v_store(columnMax + i, v_max(vx_load(columnMax + i), vx_load(row + i)));
#endif
        for (; i < cols; i++)
            columnMax[i] = std::max(columnMax[i], row[i]);
    }
    for (int j = 0; j < rows; j++)
    {
        float* row = m + (size_t)j * cols;
        int i = 0;
#if CV_SIMD
        for (; i + v_float32::nlanes <= cols; i += v_float32::nlanes)
            v_store(row + i, vx_load(row + i) - vx_load(columnMax + i));
#endif
        for (; i < cols; i++)
            row[i] -= columnMax[i];
    }
    Mat all(rows, cols, CV_32F, m);
    cv::exp(all, all);  // OpenCV's vectorised exp
    std::fill(columnScale, columnScale + cols, 0.f);
    for (int j = 0; j < rows; j++)
    {
        const float* row = m + (size_t)j * cols;
        int i = 0;
#if CV_SIMD
        for (; i + v_float32::nlanes <= cols; i += v_float32::nlanes)
            v_store(columnScale + i, vx_load(columnScale + i) + vx_load(row + i));
#endif
        for (; i < cols; i++)
            columnScale[i] += row[i];
    }
    for (int i = 0; i < cols; i++)
        columnScale[i] = 1.f / columnScale[i];  // >= 1: the max's own exp(0) is in the sum
    for (int j = 0; j < rows; j++)
    {
        float* row = m + (size_t)j * cols;
        int i = 0;
#if CV_SIMD
        for (; i + v_float32::nlanes <= cols; i += v_float32::nlanes)
            v_store(row + i, vx_load(row + i) * vx_load(columnScale + i));
#endif
        for (; i < cols; i++)
            row[i] *= columnScale[i];
    }
}

#endif  // CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

CV_CPU_OPTIMIZATION_NAMESPACE_END
}}}  // namespace cv::tstdepth::kernels
