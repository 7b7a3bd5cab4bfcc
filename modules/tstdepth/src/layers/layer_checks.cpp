// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "../precomp.hpp"
#include "layer_checks.hpp"

namespace cv { namespace tstdepth {

std::string layerLabel(const dnn::Layer& layer, const char* op)
{
    return format("%s '%s'", op, layer.name.c_str());
}

void checkInputs4D(const std::vector<dnn::MatShape>& inputs, size_t count, const std::string& label)
{
    if (inputs.size() != count)
        CV_Error(Error::StsBadArg,
                 format("%s: expects %d input(s), got %d", label.c_str(), (int)count, (int)inputs.size()));
    for (size_t i = 0; i < inputs.size(); i++)
    {
        const dnn::MatShape& s = inputs[i];
        // A 0 extent is legal here: OpenCV's ONNX importer infers shapes once at import time with
        // the model's dynamic axes (batch, height, width) set to 0. forward() sees real sizes.
        bool negative = false;
        for (int d : s)
            negative |= d < 0;
        if (s.size() != 4 || negative)
            CV_Error(Error::StsBadArg, format("%s: input %d must be a 4-D N x C x H x W tensor, got "
                                              "shape %s",
                                              label.c_str(), (int)i, dnn::toString(s).c_str()));
    }
}

void checkInputChannels(const dnn::MatShape& shape, int expected, const std::string& label)
{
    CV_Assert(shape.size() == 4);
    if (shape[1] != expected)
        CV_Error(Error::StsUnmatchedSizes,
                 format("%s: the weights expect %d input channels, the input has %d", label.c_str(), expected,
                        shape[1]));
}

int scratchPositions(const dnn::MatShape& shape, int rows, const std::string& label)
{
    CV_Assert(shape.size() == 4);
    const double positions = (double)shape[2] * shape[3];
    if ((double)rows * positions > INT_MAX)
        CV_Error(Error::StsOutOfRange, format("%s: a %d x %.0f scratch blob for a %d x %d input exceeds "
                                              "cv::dnn's blob size limit; use a smaller input size",
                                              label.c_str(), rows, positions, shape[2], shape[3]));
    return (int)positions;
}

int requiredPositiveInt(const dnn::LayerParams& params, const char* key, const std::string& label)
{
    if (!params.has(key))
        CV_Error(Error::StsBadArg, format("%s: required attribute '%s' is missing", label.c_str(), key));
    const int v = params.get<int>(key);
    if (v < 1)
        CV_Error(Error::StsBadArg, format("%s: attribute '%s' must be >= 1, got %d", label.c_str(), key, v));
    return v;
}

int requiredStride(const dnn::LayerParams& params, const std::string& label)
{
    const int stride = requiredPositiveInt(params, "stride", label);
    if (stride > 2)
        CV_Error(Error::StsBadArg,
                 format("%s: attribute 'stride' must be 1 or 2, got %d", label.c_str(), stride));
    return stride;
}

dnn::MatShape shapeLikeReference(const std::vector<dnn::MatShape>& inputs, const std::string& label)
{
    checkInputs4D(inputs, 2, label);
    return dnn::shape(inputs[0][0], inputs[0][1], inputs[1][2], inputs[1][3]);
}

bool finalizedInputSize(InputArrayOfArrays inputsArr, int& height, int& width)
{
    std::vector<Mat> inputs;
    inputsArr.getMatVector(inputs);
    if (inputs.empty() || inputs[0].dims != 4)
        return false;
    height = inputs[0].size[2];
    width = inputs[0].size[3];
    return true;
}

}}  // namespace cv::tstdepth
