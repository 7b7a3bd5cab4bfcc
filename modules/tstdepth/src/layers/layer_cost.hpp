// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_LAYER_COST_HPP
#define OPENCV_TSTDEPTH_LAYER_COST_HPP

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <vector>

namespace cv { namespace tstdepth {

/** What one layer costs, in the convention the TST paper's numbers use (thop <= 0.0.31):
 *  convolution MACs including the bias add, 2 ops per element for each BatchNorm, 11 ops per output
 *  element for a bilinear upsampling module; attention matmuls (q k^T, a v) are not counted by thop
 *  and are kept apart so both totals can be reported. */
struct LayerCost
{
    int64 learnableParams = 0;  //!< weights, biases and BatchNorm gamma/beta (not running statistics)
    double macs = 0;  //!< thop-convention MACs
    double attentionMacs = 0;  //!< q k^T and a v multiply-accumulates (excluded from macs)
};

/** Implemented by the module's custom layers so a model's cost can be counted from the loaded
 *  cv::dnn::Net without the counter having to know each layer's internals. */
class LayerCostReporter
{
public:
    virtual ~LayerCostReporter() {}
    virtual LayerCost cost(const std::vector<dnn::MatShape>& inputs) const = 0;
};

}}  // namespace cv::tstdepth

#endif
