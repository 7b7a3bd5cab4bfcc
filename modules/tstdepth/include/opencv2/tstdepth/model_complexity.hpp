// This file is part of the cv::tstdepth module (Token-Sharing Transformer monocular depth).
// It is subject to the license terms in the LICENSE file found in the top-level directory.
#ifndef OPENCV_TSTDEPTH_MODEL_COMPLEXITY_HPP
#define OPENCV_TSTDEPTH_MODEL_COMPLEXITY_HPP

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

namespace cv { namespace tstdepth {

//! @addtogroup tstdepth
//! @{

/** @brief Size of a loaded network, counted the way the TST paper counted (thop <= 0.0.31).

- params: learnable parameters (convolution weights and biases, BatchNorm gamma and beta, the
  custom layers' projections); BatchNorm running statistics are not parameters.
- macs: convolution MACs including the bias add, 2 ops per BatchNorm element, 11 ops per output
  element of each bilinear upsampling inside the network; activations, pooling, concatenation
  and element-wise adds count 0, as thop does.
- attentionMacs: the q k^T and a v products of the attention layers, which thop does not see.
- outputResizeMacs: the final upsampling of the depth to the input size, which the paper leaves out.
*/
struct CV_EXPORTS_W_SIMPLE ModelComplexity
{
    CV_PROP_RW int64 params = 0;
    CV_PROP_RW double macs = 0;
    CV_PROP_RW double attentionMacs = 0;
    CV_PROP_RW double outputResizeMacs = 0;
    //! Types of layers that hold weights this counter does not know; they are left out of both totals.
    CV_PROP_RW std::vector<String> uncountedLayerTypes;
};

/** @brief Counts parameters and MACs of a network for an N x 3 x H x W input.
@param net a network as read by cv::dnn::readNetFromONNX (count before the first forward: cv::dnn
           fuses BatchNorm into convolutions when it sets the network up).
@param inputSize the network input size (width x height), e.g. Size(640, 480).
@param batch the batch size N.
*/
CV_EXPORTS_W ModelComplexity computeComplexity(const dnn::Net& net, const Size& inputSize, int batch = 1);

//! @}

}}  // namespace cv::tstdepth

#endif
