// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The custom layers inside a cv::dnn::Net built in code, next to cv::dnn's own layers: one TST
// connection block (pool -> cross-attention -> FFN -> upsample -> add) fed by a standard 1x1
// convolution, checked against the same computation done layer by layer.
#include "test_layer_helpers.hpp"

namespace opencv_test { namespace {
using namespace tstdepth_helpers;

static dnn::LayerParams attentionParams(RNG& rng, int C, int Cg, int heads, int kd, int vd)
{
    dnn::LayerParams lp;
    lp.set("num_heads", heads);
    lp.set("key_dim", kd);
    lp.set("value_dim", vd);
    const int shapes[4][2] = {{heads * kd, C}, {heads * kd, Cg}, {heads * vd, Cg}, {C, heads * vd}};
    for (const auto& s : shapes)
    {
        lp.blobs.push_back(randomTensor(rng, {s[0], s[1], 1, 1}, -0.3, 0.3));
        const std::vector<Mat> bn = randomBatchNorm(rng, s[0]);
        lp.blobs.insert(lp.blobs.end(), bn.begin(), bn.end());
    }
    return lp;
}

static dnn::LayerParams ffnParams(RNG& rng, int C)
{
    dnn::LayerParams lp;
    lp.blobs.push_back(randomTensor(rng, {2 * C, C, 1, 1}, -0.3, 0.3));
    for (const Mat& m : randomBatchNorm(rng, 2 * C))
        lp.blobs.push_back(m);
    lp.blobs.push_back(randomTensor(rng, {2 * C, 1, 3, 3}, -0.3, 0.3));
    lp.blobs.push_back(randomTensor(rng, {2 * C}, -0.3, 0.3));
    lp.blobs.push_back(randomTensor(rng, {C, 2 * C, 1, 1}, -0.3, 0.3));
    for (const Mat& m : randomBatchNorm(rng, C))
        lp.blobs.push_back(m);
    return lp;
}

TEST(LayersInNet, connection_block_with_standard_layers)
{
    RNG rng(2023);
    const int C = 16, Cg = 24, N = 2;
    const Mat feature = randomTensor(rng, {N, C, 12, 16});  // F_n
    const Mat global = randomTensor(rng, {N, C, 3, 4});  // input of the conv that makes G

    dnn::LayerParams conv;
    conv.set("kernel_size", 1);
    conv.set("num_output", Cg);
    conv.set("bias_term", true);
    conv.blobs = {randomTensor(rng, {Cg, C, 1, 1}), randomTensor(rng, {Cg})};
    const dnn::LayerParams attn = attentionParams(rng, C, Cg, 2, 4, 8);
    const dnn::LayerParams ffn = ffnParams(rng, C);

    dnn::Net net;
    net.setInputsNames({"feature", "global"});
    dnn::LayerParams lp = conv;
    const int convId = net.addLayer("g_conv", "Convolution", lp);
    net.connect(0, 1, convId, 0);
    lp = dnn::LayerParams();
    const int poolId = net.addLayer("pool", cv::tstdepth::AdaptiveAvgPoolLikeLayer::kType, lp);
    net.connect(0, 0, poolId, 0);
    net.connect(convId, 0, poolId, 1);
    lp = attn;
    const int attnId = net.addLayer("attn", cv::tstdepth::SharedTokenAttentionLayer::kType, lp);
    net.connect(poolId, 0, attnId, 0);
    net.connect(convId, 0, attnId, 1);
    lp = ffn;
    const int ffnId = net.addLayer("ffn", cv::tstdepth::TokenFFNLayer::kType, lp);
    net.connect(attnId, 0, ffnId, 0);
    lp = dnn::LayerParams();
    const int upId = net.addLayer("up", cv::tstdepth::ResizeBilinearLikeLayer::kType, lp);
    net.connect(ffnId, 0, upId, 0);
    net.connect(0, 0, upId, 1);
    lp = dnn::LayerParams();
    lp.set("operation", "sum");
    const int addId = net.addLayer("add", "Eltwise", lp);
    net.connect(0, 0, addId, 0);
    net.connect(upId, 0, addId, 1);

    net.setInput(feature, "feature");
    net.setInput(global, "global");
    const Mat out = net.forward("add").clone();

    // The same computation, one layer at a time.
    const Mat g = runLayer("Convolution", conv, {global});
    const Mat t = runLayer(cv::tstdepth::AdaptiveAvgPoolLikeLayer::kType, dnn::LayerParams(), {feature, g});
    const Mat a = runLayer(cv::tstdepth::SharedTokenAttentionLayer::kType, attn, {t, g});
    const Mat f = runLayer(cv::tstdepth::TokenFFNLayer::kType, ffn, {a});
    const Mat up = runLayer(cv::tstdepth::ResizeBilinearLikeLayer::kType, dnn::LayerParams(), {f, feature});
    Mat expected;
    cv::add(feature, up, expected);

    ASSERT_EQ(dnn::shape(out), dnn::shape(feature));
    EXPECT_LE(relativeError(out, expected), 1e-6);
    EXPECT_GT(cv::norm(up), 0.1);  // the block really changed the feature

    // A second forward at another input size re-plans the shapes: nothing is baked into the net.
    const Mat feature2 = randomTensor(rng, {1, C, 9, 7}), global2 = randomTensor(rng, {1, C, 2, 3});
    net.setInput(feature2, "feature");
    net.setInput(global2, "global");
    EXPECT_EQ(dnn::shape(net.forward("add")), dnn::shape(feature2));
}

TEST(LayersInNet, registered_under_the_onnx_domain_names)
{
    cv::tstdepth::registerLayers();
    cv::tstdepth::registerLayers();  // idempotent
    for (const char* type : {"tstdepth.SharedTokenAttention", "tstdepth.TokenFFN",
                             "tstdepth.AdaptiveAvgPoolLike", "tstdepth.ResizeBilinearLike"})
        EXPECT_TRUE(dnn::LayerFactory::isLayerRegistered(type)) << type;
}

}}  // namespace
