// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Parameter and MAC counting over a loaded cv::dnn::Net in the convention of the TST paper's
// Table I (thop <= 0.0.31; TST_SPEC §3, §5). The custom layers report their own cost
// (LayerCostReporter); cv::dnn's standard layers are counted here from their weights and shapes.
#include "precomp.hpp"
#include "layers/layer_cost.hpp"

#include <algorithm>

namespace cv { namespace tstdepth {

namespace {

LayerCost standardLayerCost(const dnn::Layer& layer, const std::vector<dnn::MatShape>& out, bool& known)
{
    LayerCost c;
    known = true;
    const double outElems = out.empty() ? 0.0 : (double)dnn::total(out[0]);
    if (layer.type == "Convolution")
    {
        CV_Assert(!layer.blobs.empty() && layer.blobs[0].dims == 4);
        const Mat& W = layer.blobs[0];
        const bool bias = layer.blobs.size() > 1;
        c.learnableParams = (int64)W.total() + (bias ? (int64)layer.blobs[1].total() : 0);
        const double perOutput = (double)W.size[1] * W.size[2] * W.size[3] + (bias ? 1 : 0);
        c.macs = outElems * perOutput;
    }
    else if (layer.type == "BatchNorm")
    {
        // blobs: running mean, running var, then gamma and beta when present.
        for (size_t i = 2; i < layer.blobs.size(); i++)
            c.learnableParams += (int64)layer.blobs[i].total();
        c.macs = 2.0 * outElems;
    }
    else if (layer.type == "Resize" || layer.type == "Interp")
    {
        c.macs = 11.0 * outElems;  // thop's nn.Upsample(bilinear) rule
    }
    else
    {
        // Activations, element-wise ops, concat, slice, pooling: thop counts nothing. Weights
        // here would be uncounted parameters: report the type instead of silently dropping them.
        known = layer.blobs.empty();
    }
    return c;
}

}  // namespace

ModelComplexity computeComplexity(const dnn::Net& net, const Size& inputSize, int batch)
{
    CV_Assert(!net.empty());
    if (inputSize.width <= 0 || inputSize.height <= 0 || batch <= 0)
        CV_Error(Error::StsBadArg, format("computeComplexity: input size %dx%d and batch %d must be "
                                          "positive",
                                          inputSize.width, inputSize.height, batch));
    const dnn::MatShape input = dnn::shape(batch, 3, inputSize.height, inputSize.width);

    // The final upsampling of the depth to the input size: the resize that feeds an output of the
    // net, possibly through the Identity layers OpenCV's importer inserts for graph outputs.
    std::vector<int> outputIds = net.getUnconnectedOutLayers();
    for (size_t i = 0; i < outputIds.size(); i++)
    {
        Ptr<dnn::Layer> layer = net.getLayer(outputIds[i]);
        std::vector<Ptr<dnn::Layer>> inputs = net.getLayerInputs(outputIds[i]);
        if (layer->type == "Identity" && inputs.size() == 1)
            outputIds.push_back(net.getLayerId(inputs[0]->name));
    }
    ModelComplexity result;
    for (const String& name : net.getLayerNames())
    {
        const int id = net.getLayerId(name);
        Ptr<dnn::Layer> layer = net.getLayer(id);
        std::vector<dnn::MatShape> in, out;
        net.getLayerShapes(input, id, in, out);

        LayerCost c;
        bool known = true;
        if (const LayerCostReporter* reporter = dynamic_cast<const LayerCostReporter*>(layer.get()))
            c = reporter->cost(in);
        else
            c = standardLayerCost(*layer, out, known);
        if (!known && std::find(result.uncountedLayerTypes.begin(), result.uncountedLayerTypes.end(),
                                layer->type) == result.uncountedLayerTypes.end())
            result.uncountedLayerTypes.push_back(layer->type);

        const bool isOutputResize = layer->type == ResizeBilinearLikeLayer::kType &&
                                    std::find(outputIds.begin(), outputIds.end(), id) != outputIds.end();
        result.params += c.learnableParams;
        (isOutputResize ? result.outputResizeMacs : result.macs) += c.macs;
        result.attentionMacs += c.attentionMacs;
    }
    return result;
}

}}  // namespace cv::tstdepth
