// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_LAYER_CHECKS_HPP
#define OPENCV_TSTDEPTH_LAYER_CHECKS_HPP

#include <opencv2/dnn.hpp>
#include <string>
#include <vector>

namespace cv { namespace tstdepth {

//! "SharedTokenAttention 'conn.0.attn'": how every message of a layer starts.
std::string layerLabel(const dnn::Layer& layer, const char* op);

//! Throws unless there are exactly `count` inputs and each is 4-D (N x C x H x W); 0 = not known yet.
void checkInputs4D(const std::vector<dnn::MatShape>& inputs, size_t count, const std::string& label);

//! Throws unless the 4-D input `shape` has the `expected` channels the layer's weights were read for.
void checkInputChannels(const dnn::MatShape& shape, int expected, const std::string& label);

/** H * W of a 4-D shape, for a rows x (H * W) scratch blob; throws when the blob would exceed
 *  cv::dnn's int-sized blobs (a corrupt model's or a huge input's shapes), computed without
 *  integer overflow. */
int scratchPositions(const dnn::MatShape& shape, int rows, const std::string& label);

//! Reads a required positive integer attribute, with a message that names it when it is missing.
int requiredPositiveInt(const dnn::LayerParams& params, const char* key, const std::string& label);

//! Reads the required attribute 'stride' of the convolution ops: 1 or 2.
int requiredStride(const dnn::LayerParams& params, const std::string& label);

/** Output shape of the "...Like" ops: input 0's N x C with input 1's H x W. Checks two 4-D inputs.
 *  Input 1 is only a size reference; its batch and channels are not used. */
dnn::MatShape shapeLikeReference(const std::vector<dnn::MatShape>& inputs, const std::string& label);

//! Input 0's H x W as finalize() receives it; false when it is not a 4-D blob (not sized yet).
bool finalizedInputSize(InputArrayOfArrays inputs, int& height, int& width);

}}  // namespace cv::tstdepth

#endif
