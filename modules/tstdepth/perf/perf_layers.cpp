// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The custom layers at the shapes TST uses for a 480x640 input (tokens 15x20): connection block n
// has C_n = 64 / 128 / 160 channels and 2 / 4 / 5 heads, the shared token has 160 channels.
#include "perf_precomp.hpp"

namespace opencv_test { namespace {

struct Level
{
    int channels, heads, featureH, featureW;
};
// F1 (1/8, 60x80), F2 (1/16, 30x40), F3 (1/32, 15x20) of TST at 480x640.
static const Level kLevels[] = {{64, 2, 60, 80}, {128, 4, 30, 40}, {160, 5, 15, 20}};
static const int kGlobalChannels = 160, kTokenH = 15, kTokenW = 20;

static Mat tensor(std::vector<int> shape)
{
    Mat m((int)shape.size(), shape.data(), CV_32F);
    randu(m, -1, 1);
    return m;
}

static std::vector<Mat> batchNorm(int c)
{
    Mat gamma = tensor({c}), beta = tensor({c}), mean = tensor({c}), var(1, c, CV_32F);
    randu(var, 0.5, 1.5);
    return {gamma, beta, mean, var};
}

static void appendConvBN(dnn::LayerParams& lp, std::vector<int> shape)
{
    lp.blobs.push_back(tensor(shape));
    for (const Mat& m : batchNorm(shape[0]))
        lp.blobs.push_back(m);
}

/** A net of one layer whose inputs are the given tensors; forward() is what the cycle times. */
static dnn::Net singleLayerNet(const std::string& type, dnn::LayerParams lp, const std::vector<Mat>& inputs)
{
    dnn::Net net;
    const int id = net.addLayer("layer", type, lp);
    std::vector<String> names;
    for (size_t i = 0; i < inputs.size(); i++)
    {
        names.push_back(format("in%d", (int)i));
        net.connect(0, (int)i, id, (int)i);
    }
    net.setInputsNames(names);
    for (size_t i = 0; i < inputs.size(); i++)
        net.setInput(inputs[i], names[i]);
    net.forward();  // allocate once, outside the timed cycle
    return net;
}

typedef perf::TestBaseWithParam<int> TstConnectionLevel;

PERF_TEST_P(TstConnectionLevel, SharedTokenAttention, testing::Values(0, 1, 2))
{
    const Level& l = kLevels[GetParam()];
    dnn::LayerParams lp;
    lp.set("num_heads", l.heads);
    lp.set("key_dim", 16);
    lp.set("value_dim", 32);
    appendConvBN(lp, {16 * l.heads, l.channels, 1, 1});
    appendConvBN(lp, {16 * l.heads, kGlobalChannels, 1, 1});
    appendConvBN(lp, {32 * l.heads, kGlobalChannels, 1, 1});
    appendConvBN(lp, {l.channels, 32 * l.heads, 1, 1});
    Mat t = tensor({1, l.channels, kTokenH, kTokenW}), g = tensor({1, kGlobalChannels, kTokenH, kTokenW});
    declare.in(t, g);
    dnn::Net net = singleLayerNet(cv::tstdepth::SharedTokenAttentionLayer::kType, lp, {t, g});
    TEST_CYCLE() net.forward();
    SANITY_CHECK_NOTHING();
}

PERF_TEST_P(TstConnectionLevel, TokenFFN, testing::Values(0, 1, 2))
{
    const Level& l = kLevels[GetParam()];
    dnn::LayerParams lp;
    appendConvBN(lp, {2 * l.channels, l.channels, 1, 1});
    lp.blobs.push_back(tensor({2 * l.channels, 1, 3, 3}));
    lp.blobs.push_back(tensor({2 * l.channels}));
    appendConvBN(lp, {l.channels, 2 * l.channels, 1, 1});
    Mat t = tensor({1, l.channels, kTokenH, kTokenW});
    declare.in(t);
    dnn::Net net = singleLayerNet(cv::tstdepth::TokenFFNLayer::kType, lp, {t});
    TEST_CYCLE() net.forward();
    SANITY_CHECK_NOTHING();
}

PERF_TEST_P(TstConnectionLevel, AdaptiveAvgPoolLike, testing::Values(0, 1))
{
    const Level& l = kLevels[GetParam()];
    Mat x = tensor({1, l.channels, l.featureH, l.featureW}), ref = tensor({1, 1, kTokenH, kTokenW});
    declare.in(x);
    dnn::Net net =
        singleLayerNet(cv::tstdepth::AdaptiveAvgPoolLikeLayer::kType, dnn::LayerParams(), {x, ref});
    TEST_CYCLE() net.forward();
    SANITY_CHECK_NOTHING();
}

PERF_TEST_P(TstConnectionLevel, ResizeBilinearLike, testing::Values(0, 1))
{
    const Level& l = kLevels[GetParam()];
    Mat x = tensor({1, l.channels, kTokenH, kTokenW}), ref = tensor({1, 1, l.featureH, l.featureW});
    declare.in(x);
    dnn::Net net = singleLayerNet(cv::tstdepth::ResizeBilinearLikeLayer::kType, dnn::LayerParams(), {x, ref});
    TEST_CYCLE() net.forward();
    SANITY_CHECK_NOTHING();
}

}}  // namespace

// The fused ops at TST's 480x640 shapes (doc/custom_ops.md §5-7).
namespace opencv_test { namespace {

struct IRRow
{
    int cin, t, cout, k, s, h, w;
};
// encoder rows 1 (16 -> 64 -> 32, s2 at 240x320), 4 (64 -> 192 -> 64, k5 at 60x80) and 8 (160 -> 960 -> 160 at 15x20)
static const IRRow kRows[] = {{16, 4, 32, 3, 2, 240, 320},
                              {64, 3, 64, 5, 1, 60, 80},
                              {160, 6, 160, 5, 1, 15, 20}};

typedef perf::TestBaseWithParam<int> TstEncoderRow;

PERF_TEST_P(TstEncoderRow, InvertedResidual, testing::Values(0, 1, 2))
{
    const IRRow& r = kRows[GetParam()];
    const int hidden = r.cin * r.t;
    dnn::LayerParams lp;
    lp.set("stride", r.s);
    lp.set("residual", r.s == 1 && r.cin == r.cout ? 1 : 0);
    appendConvBN(lp, {hidden, r.cin, 1, 1});
    appendConvBN(lp, {hidden, 1, r.k, r.k});
    appendConvBN(lp, {r.cout, hidden, 1, 1});
    Mat x = tensor({1, r.cin, r.h, r.w});
    declare.in(x);
    dnn::Net net = singleLayerNet(cv::tstdepth::InvertedResidualLayer::kType, lp, {x});
    TEST_CYCLE() net.forward();
    SANITY_CHECK_NOTHING();
}

typedef perf::TestBaseWithParam<int> TstDecoderLevel;

// SFF at 1/32, 1/16, 1/8 of 480x640
PERF_TEST_P(TstDecoderLevel, SelectiveFeatureFusion, testing::Values(0, 1, 2))
{
    const int h = 15 << GetParam(), w = 20 << GetParam();
    dnn::LayerParams lp;
    for (int i = 0; i < 2; i++)
    {
        const int co = i == 0 ? 64 : 32, ci = i == 0 ? 128 : 64;
        lp.blobs.push_back(tensor({co, ci, 3, 3}));
        lp.blobs.push_back(tensor({co}));
        for (const Mat& m : batchNorm(co))
            lp.blobs.push_back(m);
    }
    lp.blobs.push_back(tensor({2, 32, 3, 3}));
    lp.blobs.push_back(tensor({2}));
    Mat l = tensor({1, 64, h, w}), g = tensor({1, 64, h, w});
    declare.in(l, g);
    dnn::Net net = singleLayerNet(cv::tstdepth::SelectiveFeatureFusionLayer::kType, lp, {l, g});
    TEST_CYCLE() net.forward();
    SANITY_CHECK_NOTHING();
}

PERF_TEST(TstHead, DepthHead_120x160)
{
    dnn::LayerParams lp;
    lp.set("max_depth", 10.0);
    lp.blobs = {tensor({64, 64, 3, 3}), tensor({64}), tensor({1, 64, 3, 3}), tensor({1})};
    Mat x = tensor({1, 64, 120, 160});
    declare.in(x);
    dnn::Net net = singleLayerNet(cv::tstdepth::DepthHeadLayer::kType, lp, {x});
    TEST_CYCLE() net.forward();
    SANITY_CHECK_NOTHING();
}

// TST's stem at 480x640 (3 -> 16, 3x3 stride 2, BatchNorm folded, ReLU): cin = 3 and stride 2 make
// the im2col copy, not the GEMM, the cost.
PERF_TEST(TstStem, Conv_3to16_s2_480x640)
{
    dnn::LayerParams lp;
    lp.set("stride", 2);
    lp.set("activation", "relu");
    lp.blobs = {tensor({16, 3, 3, 3}), tensor({16})};
    Mat x = tensor({1, 3, 480, 640});
    declare.in(x);
    dnn::Net net = singleLayerNet(cv::tstdepth::ConvLayer::kType, lp, {x});
    TEST_CYCLE() net.forward();
    SANITY_CHECK_NOTHING();
}

}}  // namespace
