// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_RESAMPLE_HPP
#define OPENCV_TSTDEPTH_KERNELS_RESAMPLE_HPP

namespace cv { namespace tstdepth { namespace kernels {

/** PyTorch adaptive_avg_pool2d of `planes` inH x inW planes to outH x outW: output cell (i, j)
 *  averages rows [floor(i*inH/outH), ceil((i+1)*inH/outH)) and the same for columns. */
void adaptiveAvgPool(const float* in, float* out, int planes, int inH, int inW, int outH, int outW);

/** PyTorch interpolate(mode="bilinear", align_corners=False) of `planes` planes to outH x outW:
 *  source coordinate (d + 0.5) * in/out - 0.5, clamped below at 0, neighbours clamped at the edge.
 *  With `addend` (planes x outH x outW): out = addend + resized, added as each output row is made
 *  (the rounding of `addend + interpolate(...)` in float). */
void resizeBilinear(const float* in, float* out, int planes, int inH, int inW, int outH, int outW,
                    const float* addend = nullptr);

}}}  // namespace cv::tstdepth::kernels

#endif
