// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_CONV_BN_HPP
#define OPENCV_TSTDEPTH_CONV_BN_HPP

#include "../kernels/conv_gemm.hpp"
#include "../kernels/int8.hpp"
#include "../kernels/pointwise_conv.hpp"

#include <opencv2/core.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace cv { namespace tstdepth {

/** A convolution with its BatchNorm folded in: out = W * in + b, W stored Cout x (Cin*kh*kw)
 *  row-major. It remembers whether the file stored the BatchNorm unfolded, because the paper's
 *  parameter and MAC counts differ between "conv + BN" and "conv with bias". */
struct FoldedConv
{
    Mat weights;  //!< CV_32F, Cout x (Cin*kh*kw), continuous
    Mat bias;  //!< CV_32F, Cout x 1
    //! 3x3 convs with Cin > 1 where a Winograd kernel runs (winogradAvailable): the filters in
    //! the Winograd domain (kernels/winograd_conv.hpp), for convKxK's `winograd` argument; empty
    //! otherwise.
    std::vector<float> winograd;
    //! At PRECISION_BF16 (setPrecision): the weights as bf16 pairs (kernels/bf16.hpp); empty
    //! otherwise. The Winograd filters stay float32 (kernels/conv_gemm.hpp says why).
    std::vector<uint32_t> weightsBf16;
    //! At PRECISION_INT8 (setPrecision): the weights quantised per output channel
    //! (kernels/int8.hpp) where a row holds >= 16 of them (1x1) or >= 32 (kxk); null otherwise. The Winograd filters
    //! stay float32.
    std::shared_ptr<kernels::Int8Weights> weightsInt8;
    int outChannels = 0;
    int inChannels = 0;  //!< per group
    int kernelArea = 1;
    bool fromBatchNorm = false;  //!< stored as conv (no bias) + BatchNorm(gamma, beta, mean, var)
    bool convBias = false;  //!< with fromBatchNorm: the conv has its own bias too (GLPDepth)

    //! Learnable parameters as stored in the file: W + (gamma, beta) or W + b.
    int64 learnableParams() const;
    //! What convKxK's `winograd` argument takes: null when there is no transformed copy.
    const float* winogradFilters() const { return winograd.empty() ? nullptr : winograd.data(); }
    //! The weights (from output channel `row` on) in the precision set by setPrecision.
    kernels::GemmWeights gemmWeights(int row = 0) const
    {
        return kernels::GemmWeights(weights.ptr<float>(), weightsBf16.empty() ? nullptr : weightsBf16.data(),
                                    weightsInt8.get())
            .fromRow(row, weights.cols);
    }
    /** convKxK's plan (kernels/conv_gemm.hpp) for a height x width input of this k x k conv:
     *  made once per input size and kept (the layers ask for it in finalize(), with the sizes
     *  cv::dnn gives; a forward with another size makes a new one). */
    const kernels::ConvPlan& planFor(int height, int width, int k, int stride)
    {
        if (plan.height != height || plan.width != width)
            plan = kernels::planConvKxK(inChannels, height, width, k, stride, outChannels, !winograd.empty());
        return plan;
    }
    kernels::ConvPlan plan;  //!< the last planFor's
    //! PRECISION_BF16: makes the bf16 pairs of the weights; PRECISION_INT8: their int8 rows;
    //! PRECISION_FP32: frees both. Only for a precision this machine runs; not while a forward runs.
    void setPrecision(int precision);
    //! thop-convention MACs for `positions` output pixels: conv + (BN: 2/elem, bias: 1/elem).
    double macs(double positions) const;
};

/** Reads one convolution starting at blobs[first]: either 5 blobs (W, gamma, beta, mean, var) when
 *  `batchNorm`, or 2 blobs (W, b). W may be 4-D (Cout x Cin x kh x kw) or 2-D (Cout x Cin).
 *  `what` names the convolution in error messages ("SharedTokenAttention 'name': q projection"). */
FoldedConv readConv(const std::vector<Mat>& blobs, size_t first, bool batchNorm, float eps, int kernelArea,
                    const std::string& what);

/** Reads a convolution with bias followed by BatchNorm: 6 blobs (W, b, gamma, beta, mean, var)
 *  from blobs[first], folded in double: b' = beta + (b - mean) * gamma / sqrt(var + eps). */
FoldedConv readConvBiasBN(const std::vector<Mat>& blobs, size_t first, float eps, int kernelArea,
                          const std::string& what);

//! Throws a cv::Exception naming `what` unless conv.outChannels == outC and conv.inChannels == inC.
void checkConvShape(const FoldedConv& conv, int outC, int inC, const std::string& what);

}}  // namespace cv::tstdepth

#endif
