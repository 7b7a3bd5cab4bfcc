// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Small helpers the layer tests share: random tensors, running one layer in a cv::dnn::Net, and a
// relative error. Nothing here computes a layer's result: the references live in each test file.
#ifndef OPENCV_TSTDEPTH_TEST_LAYER_HELPERS_HPP
#define OPENCV_TSTDEPTH_TEST_LAYER_HELPERS_HPP

#include "test_precomp.hpp"

namespace opencv_test { namespace tstdepth_helpers {
using namespace cv;

//! A float32 tensor of the given shape with values uniform in [lo, hi).
inline Mat randomTensor(RNG& rng, const std::vector<int>& shape, double lo = -1, double hi = 1)
{
    Mat m((int)shape.size(), shape.data(), CV_32F);
    rng.fill(m, RNG::UNIFORM, lo, hi);
    return m;
}

/** BatchNorm parameters (gamma, beta, mean, var) with non-trivial values: an untrained BN
 *  (gamma 0 or 1, mean 0, var 1) would hide a wrong fold or a mixed-up channel order. */
inline std::vector<Mat> randomBatchNorm(RNG& rng, int channels)
{
    return {randomTensor(rng, {channels}, 0.5, 1.5), randomTensor(rng, {channels}, -0.5, 0.5),
            randomTensor(rng, {channels}, -0.5, 0.5), randomTensor(rng, {channels}, 0.5, 2.0)};
}

/** Runs one layer of type `type` in a cv::dnn::Net fed by the given inputs (named in0, in1, ...)
 *  and returns a deep copy of its output (net.forward() returns a view the next forward reuses). */
inline Mat runLayer(const std::string& type, dnn::LayerParams params, const std::vector<Mat>& inputs)
{
    dnn::Net net;
    params.name = "layer_under_test";
    params.type = type;
    const int id = net.addLayer(params.name, type, params);
    std::vector<String> names;
    for (size_t i = 0; i < inputs.size(); i++)
    {
        names.push_back(format("in%d", (int)i));
        net.connect(0, (int)i, id, (int)i);
    }
    net.setInputsNames(names);
    for (size_t i = 0; i < inputs.size(); i++)
        net.setInput(inputs[i], names[i]);
    return net.forward().clone();
}

//! max |a - b| / max |b|, computed in double (b is the double-precision reference).
inline double relativeError(const Mat& a, const Mat& b)
{
    CV_Assert(a.total() == b.total());
    Mat ad, bd;
    a.reshape(1, 1).convertTo(ad, CV_64F);
    b.reshape(1, 1).convertTo(bd, CV_64F);
    const double scale = std::max(cv::norm(bd, NORM_INF), 1e-30);
    return cv::norm(ad, bd, NORM_INF) / scale;
}

//! The layer refuses these input shapes (too large for cv::dnn's int-sized blobs) at shape
//! inference, with a message naming the limit, instead of overflowing int.
inline void expectShapesRefusedAsTooLarge(const Ptr<dnn::Layer>& layer,
                                          const std::vector<dnn::MatShape>& inputs)
{
    std::vector<dnn::MatShape> outputs, internals;
    try
    {
        layer->getMemoryShapes(inputs, 1, outputs, internals);
        ADD_FAILURE() << "no error for " << dnn::toString(inputs[0]);
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.err.find("blob size limit"), std::string::npos) << e.err;
    }
}

}}  // namespace opencv_test::tstdepth_helpers

#endif
