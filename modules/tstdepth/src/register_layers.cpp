// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "precomp.hpp"

namespace cv { namespace tstdepth {

template <typename LayerClass>
static Ptr<dnn::Layer> construct(dnn::LayerParams& params)
{
    return LayerClass::create(params);
}

template <typename LayerClass>
static void registerOnce()
{
    // LayerFactory keeps a stack of constructors per type; pushing ours again would only shadow it.
    if (!dnn::LayerFactory::isLayerRegistered(LayerClass::kType))
        dnn::LayerFactory::registerLayer(LayerClass::kType, construct<LayerClass>);
}

void registerLayers()
{
    registerOnce<SharedTokenAttentionLayer>();
    registerOnce<TokenFFNLayer>();
    registerOnce<AdaptiveAvgPoolLikeLayer>();
    registerOnce<ResizeBilinearLikeLayer>();
    registerOnce<InvertedResidualLayer>();
    registerOnce<SelectiveFeatureFusionLayer>();
    registerOnce<DepthHeadLayer>();
    registerOnce<ConvLayer>();
}

namespace {
// Registers the layers when the shared library is loaded, so that any program linked with it can
// read an exported TST model without calling registerLayers() first.
struct RegisterAtLoad
{
    RegisterAtLoad() { registerLayers(); }
} registerAtLoad;
}  // namespace

}}  // namespace cv::tstdepth
