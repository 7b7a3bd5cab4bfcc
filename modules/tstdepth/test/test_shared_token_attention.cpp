// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth.SharedTokenAttention against a plain double-precision reference written here with loops
// (it shares no code with the layer): doc/custom_ops.md §1.
#include "test_layer_helpers.hpp"

#include <cmath>

namespace opencv_test { namespace {
using namespace tstdepth_helpers;

struct Projection
{
    Mat W;
    std::vector<Mat> bn;
};  // W: out x in x 1 x 1, bn: gamma beta mean var

// BN(W * x) of one sample: x is C x P (double), result O x P.
static std::vector<double> project(const Projection& p, const std::vector<double>& x, int P, double eps)
{
    const int O = p.W.size[0], C = p.W.size[1];
    std::vector<double> y((size_t)O * P);
    for (int o = 0; o < O; o++)
    {
        const double g = p.bn[0].at<float>(o), b = p.bn[1].at<float>(o);
        const double m = p.bn[2].at<float>(o), v = p.bn[3].at<float>(o);
        for (int i = 0; i < P; i++)
        {
            double s = 0;
            for (int c = 0; c < C; c++)
                s += (double)p.W.ptr<float>()[o * C + c] * x[(size_t)c * P + i];
            y[(size_t)o * P + i] = (s - m) / std::sqrt(v + eps) * g + b;
        }
    }
    return y;
}

static std::vector<double> sample(const Mat& m, int b)
{
    const size_t n = m.total() / m.size[0];
    const float* p = m.ptr<float>(b);
    return std::vector<double>(p, p + n);
}

// The attention block of TopFormer with q from t, k and v from g, in double precision.
static Mat referenceAttention(const Mat& t, const Mat& g, const Projection& q, const Projection& k,
                              const Projection& v, const Projection& proj, int heads, int kd, int vd,
                              double scale, double eps)
{
    const int N = t.size[0], C = t.size[1], L = t.size[2] * t.size[3], G = g.size[2] * g.size[3];
    Mat out(t.dims, t.size.p, CV_64F);
    for (int b = 0; b < N; b++)
    {
        const std::vector<double> tb = sample(t, b), gb = sample(g, b);
        const std::vector<double> Q = project(q, tb, L, eps), K = project(k, gb, G, eps),
                                  V = project(v, gb, G, eps);
        std::vector<double> o((size_t)heads * vd * L);
        for (int h = 0; h < heads; h++)
            for (int i = 0; i < L; i++)
            {
                std::vector<double> a(G);
                double mx = -1e300;
                for (int j = 0; j < G; j++)
                {
                    double s = 0;
                    for (int d = 0; d < kd; d++)
                        s += Q[(size_t)(h * kd + d) * L + i] * K[(size_t)(h * kd + d) * G + j];
                    a[j] = s * scale;
                    mx = std::max(mx, a[j]);
                }
                double sum = 0;
                for (int j = 0; j < G; j++)
                    sum += (a[j] = std::exp(a[j] - mx));
                for (int d = 0; d < vd; d++)
                {
                    double s = 0;
                    for (int j = 0; j < G; j++)
                        s += a[j] / sum * V[(size_t)(h * vd + d) * G + j];
                    o[(size_t)(h * vd + d) * L + i] = std::min(std::max(s, 0.0), 6.0);  // ReLU6
                }
            }
        const std::vector<double> P = project(proj, o, L, eps);
        double* dst = out.ptr<double>(b);
        for (size_t i = 0; i < (size_t)C * L; i++)
            dst[i] = tb[i] + P[i];
    }
    return out;
}

struct AttentionCase
{
    int batch, localC, globalC, heads, keyDim, valueDim;
    Size localSize, globalSize;  // width x height
    double scale;
};

static void PrintTo(const AttentionCase& c, std::ostream* os)
{
    *os << "N" << c.batch << "_t" << c.localC << "x" << c.localSize.height << "x" << c.localSize.width << "_g"
        << c.globalC << "x" << c.globalSize.height << "x" << c.globalSize.width << "_heads" << c.heads
        << "_scale" << c.scale;
}

class SharedTokenAttention : public testing::TestWithParam<AttentionCase>
{
protected:
    RNG rng{0x7573};
    Projection randomProjection(int out, int in)
    {
        const double r = 1.0 / std::sqrt((double)in);
        return {randomTensor(rng, {out, in, 1, 1}, -r, r), randomBatchNorm(rng, out)};
    }
};

TEST_P(SharedTokenAttention, matches_double_precision_reference)
{
    const AttentionCase c = GetParam();
    const Mat t = randomTensor(rng, {c.batch, c.localC, c.localSize.height, c.localSize.width}, -2, 2);
    const Mat g = randomTensor(rng, {c.batch, c.globalC, c.globalSize.height, c.globalSize.width}, -2, 2);
    const Projection q = randomProjection(c.heads * c.keyDim, c.localC);
    const Projection k = randomProjection(c.heads * c.keyDim, c.globalC);
    const Projection v = randomProjection(c.heads * c.valueDim, c.globalC);
    const Projection proj = randomProjection(c.localC, c.heads * c.valueDim);
    const double eps = 1e-5;

    dnn::LayerParams lp;
    lp.set("num_heads", c.heads);
    lp.set("key_dim", c.keyDim);
    lp.set("value_dim", c.valueDim);
    lp.set("scale", c.scale);
    for (const Projection* p : {&q, &k, &v, &proj})
    {
        lp.blobs.push_back(p->W);
        lp.blobs.insert(lp.blobs.end(), p->bn.begin(), p->bn.end());
    }
    const Mat out = runLayer(cv::tstdepth::SharedTokenAttentionLayer::kType, lp, {t, g});
    const Mat ref = referenceAttention(t, g, q, k, v, proj, c.heads, c.keyDim, c.valueDim, c.scale, eps);

    ASSERT_EQ(dnn::shape(out), dnn::shape(t));
    EXPECT_LE(relativeError(out, ref), 1e-5);
}

// TST's three blocks (heads 2/4/5, key 16, value 32) at token grids of 480x640 (15x20) and 240x320
// (8x10), TST-S channels, tokens of different sizes, non-square grids, batch 3 and both scales.
INSTANTIATE_TEST_CASE_P(
    Tstdepth, SharedTokenAttention,
    testing::Values(AttentionCase{1, 64, 160, 2, 16, 32, Size(20, 15), Size(20, 15), 1.0},
                    AttentionCase{1, 128, 160, 4, 16, 32, Size(20, 15), Size(20, 15), 1.0},
                    AttentionCase{1, 160, 160, 5, 16, 32, Size(20, 15), Size(20, 15), 0.25},
                    AttentionCase{3, 48, 128, 2, 16, 32, Size(10, 8), Size(10, 8), 1.0},
                    AttentionCase{3, 96, 128, 4, 16, 32, Size(7, 3), Size(5, 4), 0.25},
                    AttentionCase{1, 128, 128, 5, 16, 32, Size(40, 12), Size(20, 6), 1.0},
                    AttentionCase{2, 8, 12, 3, 4, 5, Size(1, 1), Size(9, 2), 1.0}));

// The folded form (conv weight + bias per projection, as for a net built in code) equals the
// unfolded one with the BatchNorm folded by hand here.
TEST(SharedTokenAttention, folded_form_equals_unfolded_form)
{
    RNG rng(11);
    const int C = 24, Cg = 40, heads = 2, kd = 4, vd = 8;
    const Mat t = randomTensor(rng, {2, C, 3, 4}), g = randomTensor(rng, {2, Cg, 5, 2});
    dnn::LayerParams unfolded, folded;
    for (const char* key : {"num_heads", "key_dim", "value_dim"})
    {
        const int value = std::string(key) == "num_heads" ? heads : std::string(key) == "key_dim" ? kd : vd;
        unfolded.set(key, value);
        folded.set(key, value);
    }
    const int shapes[4][2] = {{heads * kd, C}, {heads * kd, Cg}, {heads * vd, Cg}, {C, heads * vd}};
    for (const auto& s : shapes)
    {
        const Mat W = randomTensor(rng, {s[0], s[1], 1, 1});
        const std::vector<Mat> bn = randomBatchNorm(rng, s[0]);
        unfolded.blobs.push_back(W);
        unfolded.blobs.insert(unfolded.blobs.end(), bn.begin(), bn.end());
        Mat Wf = W.clone(), bf(s[0], 1, CV_32F);
        for (int o = 0; o < s[0]; o++)
        {
            const double f = bn[0].at<float>(o) / std::sqrt(bn[3].at<float>(o) + 1e-5);
            for (int i = 0; i < s[1]; i++)
                Wf.ptr<float>()[o * s[1] + i] = (float)(W.ptr<float>()[o * s[1] + i] * f);
            bf.at<float>(o) = (float)(bn[1].at<float>(o) - bn[2].at<float>(o) * f);
        }
        folded.blobs.push_back(Wf);
        folded.blobs.push_back(bf);
    }
    const Mat a = runLayer(cv::tstdepth::SharedTokenAttentionLayer::kType, unfolded, {t, g});
    const Mat b = runLayer(cv::tstdepth::SharedTokenAttentionLayer::kType, folded, {t, g});
    EXPECT_LE(relativeError(a, b), 1e-5);
}

// ---- error paths: each gives a cv::Exception, never a crash --------------------------------------

class SharedTokenAttentionErrors : public testing::Test
{
protected:
    RNG rng{5};
    dnn::LayerParams params(int heads = 2, int kd = 4, int vd = 8, int C = 16, int Cg = 24)
    {
        dnn::LayerParams lp;
        lp.set("num_heads", heads);
        lp.set("key_dim", kd);
        lp.set("value_dim", vd);
        const int shapes[4][2] = {{2 * kd, C}, {2 * kd, Cg}, {2 * vd, Cg}, {C, 2 * vd}};
        for (const auto& s : shapes)
        {
            lp.blobs.push_back(randomTensor(rng, {s[0], s[1], 1, 1}));
            const std::vector<Mat> bn = randomBatchNorm(rng, s[0]);
            lp.blobs.insert(lp.blobs.end(), bn.begin(), bn.end());
        }
        return lp;
    }
    const Mat t = randomTensor(rng, {1, 16, 3, 4});
    const Mat g = randomTensor(rng, {1, 24, 2, 2});
};

TEST_F(SharedTokenAttentionErrors, wrong_input_count)
{
    EXPECT_THROW(runLayer(cv::tstdepth::SharedTokenAttentionLayer::kType, params(), {t}), cv::Exception);
    EXPECT_THROW(runLayer(cv::tstdepth::SharedTokenAttentionLayer::kType, params(), {t, g, g}),
                 cv::Exception);
}

TEST_F(SharedTokenAttentionErrors, channel_mismatch_with_weights)
{
    const Mat t8 = randomTensor(rng, {1, 8, 3, 4});
    EXPECT_THROW(runLayer(cv::tstdepth::SharedTokenAttentionLayer::kType, params(), {t8, g}), cv::Exception);
    EXPECT_THROW(runLayer(cv::tstdepth::SharedTokenAttentionLayer::kType, params(), {t, t}), cv::Exception);
}

TEST_F(SharedTokenAttentionErrors, non_4d_input)
{
    const Mat t3 = randomTensor(rng, {16, 3, 4});
    EXPECT_THROW(runLayer(cv::tstdepth::SharedTokenAttentionLayer::kType, params(), {t3, g}), cv::Exception);
}

TEST_F(SharedTokenAttentionErrors, batch_mismatch)
{
    const Mat g2 = randomTensor(rng, {2, 24, 2, 2});
    EXPECT_THROW(runLayer(cv::tstdepth::SharedTokenAttentionLayer::kType, params(), {t, g2}), cv::Exception);
}

TEST_F(SharedTokenAttentionErrors, heads_that_do_not_divide)
{
    dnn::LayerParams lp = params();
    lp.set("num_heads", 3);  // 8 q channels, 16 v channels
    EXPECT_THROW(cv::tstdepth::SharedTokenAttentionLayer::create(lp), cv::Exception);
}

TEST_F(SharedTokenAttentionErrors, attributes_that_disagree_with_weights)
{
    dnn::LayerParams lp = params();
    lp.set("key_dim", 2);
    EXPECT_THROW(cv::tstdepth::SharedTokenAttentionLayer::create(lp), cv::Exception);
    lp = params();
    lp.erase("value_dim");
    EXPECT_THROW(cv::tstdepth::SharedTokenAttentionLayer::create(lp), cv::Exception);
    lp = params();
    lp.set("num_heads", 0);
    EXPECT_THROW(cv::tstdepth::SharedTokenAttentionLayer::create(lp), cv::Exception);
}

TEST_F(SharedTokenAttentionErrors, wrong_weight_shapes_and_counts)
{
    dnn::LayerParams lp = params();
    lp.blobs.pop_back();
    EXPECT_THROW(cv::tstdepth::SharedTokenAttentionLayer::create(lp), cv::Exception);
    lp = params();
    lp.blobs[5] = randomTensor(rng, {8, 24, 3, 3});  // a 3x3 kernel where a 1x1 is required
    EXPECT_THROW(cv::tstdepth::SharedTokenAttentionLayer::create(lp), cv::Exception);
    lp = params();
    lp.blobs[10] = randomTensor(rng, {16, 20, 1, 1});  // v disagrees with k about the global channels
    EXPECT_THROW(cv::tstdepth::SharedTokenAttentionLayer::create(lp), cv::Exception);
    lp = params();
    lp.blobs[1] = randomTensor(rng, {7});  // BN gamma of the wrong length
    EXPECT_THROW(cv::tstdepth::SharedTokenAttentionLayer::create(lp), cv::Exception);
    lp = params();
    lp.blobs[4].at<float>(0) = -1.f;  // negative running variance
    EXPECT_THROW(cv::tstdepth::SharedTokenAttentionLayer::create(lp), cv::Exception);
}

TEST_F(SharedTokenAttentionErrors, message_names_the_layer_and_the_fix)
{
    const Mat t8 = randomTensor(rng, {1, 8, 3, 4});
    try
    {
        runLayer(cv::tstdepth::SharedTokenAttentionLayer::kType, params(), {t8, g});
        FAIL() << "no exception";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.msg.find("SharedTokenAttention 'layer_under_test'"), std::string::npos) << e.msg;
        EXPECT_NE(e.msg.find("16 local-token channels"), std::string::npos) << e.msg;
    }
}

}}  // namespace

namespace opencv_test { namespace {
using namespace tstdepth_helpers;

TEST(SharedTokenAttention, attention_maps_larger_than_a_dnn_blob_are_an_error)
{
    // 1 x 2 heads x 40000 x 40000 weights > INT_MAX elements: checked from the shapes alone.
    RNG rng(8);
    dnn::LayerParams lp;
    lp.set("num_heads", 2);
    lp.set("key_dim", 2);
    lp.set("value_dim", 2);
    const int shapes[4][2] = {{4, 3}, {4, 3}, {4, 3}, {3, 4}};
    for (const auto& s : shapes)
    {
        lp.blobs.push_back(randomTensor(rng, {s[0], s[1], 1, 1}));
        lp.blobs.push_back(randomTensor(rng, {s[0]}));
    }
    Ptr<dnn::Layer> layer = cv::tstdepth::SharedTokenAttentionLayer::create(lp);
    std::vector<dnn::MatShape> outs, internals;
    const dnn::MatShape big = dnn::shape(1, 3, 200, 200);
    EXPECT_THROW(layer->getMemoryShapes({big, big}, 1, outs, internals), cv::Exception);
    // grids whose H x W alone overflows int (a corrupt model's shapes, found by the model fuzzer):
    // the same error, computed without integer overflow
    const dnn::MatShape huge = dnn::shape(1, 3, 65536, 65536), one = dnn::shape(1, 3, 1, 1);
    for (const auto& pair :
         {std::make_pair(huge, one), std::make_pair(one, huge), std::make_pair(huge, huge)})
        expectShapesRefusedAsTooLarge(layer, {pair.first, pair.second});
    // a 0 extent (a dynamic axis at import time) beside a huge one is no smaller grid: the batch of 0
    // found by the model fuzzer, and a side of 0
    const dnn::MatShape zeroBatch = dnn::shape(0, 3, 65536, 65536), zeroSide = dnn::shape(1, 3, 0, 1 << 30);
    expectShapesRefusedAsTooLarge(layer, {zeroBatch, zeroBatch});
    expectShapesRefusedAsTooLarge(layer, {zeroSide, one});
    // the projections count too: 2^29 local tokens x 1 global make 2^30 attention weights (within
    // the limit) but 2 heads x key_dim 2 x 2^29 = 2^31 q values (beyond it)
    expectShapesRefusedAsTooLarge(layer, {dnn::shape(1, 3, 1, 1 << 29), one});
    const dnn::MatShape ok = dnn::shape(1, 3, 20, 20), importTime = dnn::shape(0, 3, 0, 0);
    EXPECT_NO_THROW(layer->getMemoryShapes({ok, ok}, 1, outs, internals));
    EXPECT_NO_THROW(layer->getMemoryShapes({importTime, importTime}, 1, outs, internals));
}

}}  // namespace
