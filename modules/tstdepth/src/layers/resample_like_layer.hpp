// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_RESAMPLE_LIKE_LAYER_HPP
#define OPENCV_TSTDEPTH_RESAMPLE_LIKE_LAYER_HPP

#include "layer_checks.hpp"
#include "layer_cost.hpp"

namespace cv { namespace tstdepth {

/** The shared body of the "...Like" ops: resample input 0 (N x C x H x W) to the spatial size of
 *  input 1 with a plane kernel `kernel(in, out, planes, inH, inW, outH, outW)`. The derived layer
 *  supplies the op name, the kernel, and its FLOP and paper-convention costs. */
template <class PublicLayer>
class ResampleLikeLayer : public PublicLayer, public LayerCostReporter
{
public:
    typedef void (*PlaneKernel)(const float*, float*, int, int, int, int, int);

    ResampleLikeLayer(const dnn::LayerParams& params, const char* op, PlaneKernel kernel)
        : op_(op), kernel_(kernel)
    {
        this->setParamsFrom(params);
    }

    bool getMemoryShapes(const std::vector<dnn::MatShape>& inputs, const int,
                         std::vector<dnn::MatShape>& outputs, std::vector<dnn::MatShape>&) const CV_OVERRIDE
    {
        outputs.assign(1, outputShape(inputs));
        return false;
    }

    void forward(InputArrayOfArrays inputsArr, OutputArrayOfArrays outputsArr,
                 OutputArrayOfArrays) CV_OVERRIDE
    {
        std::vector<Mat> inputs, outputs;
        inputsArr.getMatVector(inputs);
        outputsArr.getMatVector(outputs);
        const Mat& x = inputs[0];
        Mat& y = outputs[0];
        CV_Assert(x.type() == CV_32F && x.isContinuous() && y.isContinuous());
        kernel_(x.ptr<float>(), y.ptr<float>(), x.size[0] * x.size[1], x.size[2], x.size[3], y.size[2],
                y.size[3]);
    }

protected:
    dnn::MatShape outputShape(const std::vector<dnn::MatShape>& inputs) const
    {
        return shapeLikeReference(inputs, layerLabel(*this, op_));
    }

private:
    const char* op_;
    PlaneKernel kernel_;
};

}}  // namespace cv::tstdepth

#endif
