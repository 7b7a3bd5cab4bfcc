// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth.TokenFFN against a plain double-precision reference written here with loops:
// doc/custom_ops.md §2.
#include "test_layer_helpers.hpp"

#include <cmath>

namespace opencv_test { namespace {
using namespace tstdepth_helpers;

struct FFNWeights
{
    Mat W1;
    std::vector<Mat> bn1;
    Mat Wdw, bdw;
    Mat W2;
    std::vector<Mat> bn2;
};

static double relu6(double x)
{
    return std::min(std::max(x, 0.0), 6.0);
}

static Mat referenceFFN(const Mat& t, const FFNWeights& w, bool actAfterFc1, double eps)
{
    const int N = t.size[0], C = t.size[1], H = t.size[2], W = t.size[3], P = H * W;
    const int Hd = w.W1.size[0];
    Mat out(t.dims, t.size.p, CV_64F);
    auto bn = [&](const std::vector<Mat>& p, int c, double x) {
        return (x - p[2].at<float>(c)) / std::sqrt(p[3].at<float>(c) + eps) * p[0].at<float>(c) +
               p[1].at<float>(c);
    };
    for (int b = 0; b < N; b++)
    {
        const float* x = t.ptr<float>(b);
        std::vector<double> a((size_t)Hd * P), d((size_t)Hd * P);
        for (int o = 0; o < Hd; o++)
            for (int i = 0; i < P; i++)
            {
                double s = 0;
                for (int c = 0; c < C; c++)
                    s += (double)w.W1.ptr<float>()[o * C + c] * x[c * P + i];
                s = bn(w.bn1, o, s);
                a[(size_t)o * P + i] = actAfterFc1 ? relu6(s) : s;
            }
        for (int o = 0; o < Hd; o++)
            for (int y = 0; y < H; y++)
                for (int xx = 0; xx < W; xx++)
                {
                    double s = w.bdw.at<float>(o);
                    for (int ky = 0; ky < 3; ky++)
                        for (int kx = 0; kx < 3; kx++)
                        {
                            const int sy = y + ky - 1, sx = xx + kx - 1;
                            if (sy >= 0 && sy < H && sx >= 0 && sx < W)
                                s += (double)w.Wdw.ptr<float>()[o * 9 + ky * 3 + kx] *
                                     a[(size_t)o * P + sy * W + sx];
                        }
                    d[(size_t)o * P + y * W + xx] = relu6(s);
                }
        double* dst = out.ptr<double>(b);
        for (int c = 0; c < C; c++)
            for (int i = 0; i < P; i++)
            {
                double s = 0;
                for (int o = 0; o < Hd; o++)
                    s += (double)w.W2.ptr<float>()[c * Hd + o] * d[(size_t)o * P + i];
                dst[c * P + i] = x[c * P + i] + bn(w.bn2, c, s);
            }
    }
    return out;
}

static FFNWeights randomFFN(RNG& rng, int C, int Hd)
{
    FFNWeights w;
    w.W1 = randomTensor(rng, {Hd, C, 1, 1}, -1 / std::sqrt(C), 1 / std::sqrt(C));
    w.bn1 = randomBatchNorm(rng, Hd);
    w.Wdw = randomTensor(rng, {Hd, 1, 3, 3}, -0.4, 0.4);
    w.bdw = randomTensor(rng, {Hd}, -0.5, 0.5);
    w.W2 = randomTensor(rng, {C, Hd, 1, 1}, -1 / std::sqrt(Hd), 1 / std::sqrt(Hd));
    w.bn2 = randomBatchNorm(rng, C);
    return w;
}

static dnn::LayerParams ffnParams(const FFNWeights& w)
{
    dnn::LayerParams lp;
    lp.blobs.push_back(w.W1);
    lp.blobs.insert(lp.blobs.end(), w.bn1.begin(), w.bn1.end());
    lp.blobs.push_back(w.Wdw);
    lp.blobs.push_back(w.bdw);
    lp.blobs.push_back(w.W2);
    lp.blobs.insert(lp.blobs.end(), w.bn2.begin(), w.bn2.end());
    return lp;
}

typedef testing::TestWithParam<std::tuple<int, int, int, int, bool>> TokenFFN;  // N, C, H, W, act

TEST_P(TokenFFN, matches_double_precision_reference)
{
    const int N = std::get<0>(GetParam()), C = std::get<1>(GetParam());
    const int H = std::get<2>(GetParam()), W = std::get<3>(GetParam());
    const bool act = std::get<4>(GetParam());
    RNG rng(C * 131 + H);
    const FFNWeights w = randomFFN(rng, C, 2 * C);
    const Mat t = randomTensor(rng, {N, C, H, W}, -2, 2);
    dnn::LayerParams lp = ffnParams(w);
    lp.set("act_after_fc1", act ? 1 : 0);
    const Mat out = runLayer(cv::tstdepth::TokenFFNLayer::kType, lp, {t});
    ASSERT_EQ(dnn::shape(out), dnn::shape(t));
    EXPECT_LE(relativeError(out, referenceFFN(t, w, act, 1e-5)), 1e-5);
}

// TST / TST-S channel counts at the 480x640 (15x20) and 240x320 (8x10) token grids, 1-pixel and
// non-square planes (the depthwise border paths), batch 3, and the optional ReLU6 after fc1.
INSTANTIATE_TEST_CASE_P(
    Tstdepth, TokenFFN,
    testing::Values(std::make_tuple(1, 64, 15, 20, false), std::make_tuple(1, 160, 15, 20, false),
                    std::make_tuple(3, 48, 8, 10, false), std::make_tuple(1, 96, 1, 1, false),
                    std::make_tuple(2, 16, 1, 7, false), std::make_tuple(1, 16, 6, 2, true)));

TEST(TokenFFN, errors_are_exceptions)
{
    RNG rng(3);
    const FFNWeights w = randomFFN(rng, 8, 16);
    const Mat t = randomTensor(rng, {1, 8, 4, 4});
    EXPECT_THROW(runLayer(cv::tstdepth::TokenFFNLayer::kType, ffnParams(w), {t, t}), cv::Exception);
    EXPECT_THROW(runLayer(cv::tstdepth::TokenFFNLayer::kType, ffnParams(w),
                          {randomTensor(rng, {1, 6, 4, 4})}),
                 cv::Exception);  // channels
    EXPECT_THROW(runLayer(cv::tstdepth::TokenFFNLayer::kType, ffnParams(w), {randomTensor(rng, {8, 4, 4})}),
                 cv::Exception);  // 3-D

    // a token grid whose scratch (16 x H * W) or H x W alone overflows int
    const Ptr<dnn::Layer> ffn = cv::tstdepth::TokenFFNLayer::create(ffnParams(w));
    expectShapesRefusedAsTooLarge(ffn, {dnn::shape(1, 8, 16384, 16384)});
    expectShapesRefusedAsTooLarge(ffn, {dnn::shape(1, 8, 65536, 65536)});

    dnn::LayerParams lp = ffnParams(w);
    lp.blobs.pop_back();
    EXPECT_THROW(cv::tstdepth::TokenFFNLayer::create(lp), cv::Exception);  // blob count
    lp = ffnParams(w);
    lp.blobs[5] = randomTensor(rng, {16, 1, 5, 5});
    EXPECT_THROW(cv::tstdepth::TokenFFNLayer::create(lp), cv::Exception);  // not 3x3
    lp = ffnParams(w);
    lp.blobs[7] = randomTensor(rng, {8, 12, 1, 1});
    EXPECT_THROW(cv::tstdepth::TokenFFNLayer::create(lp), cv::Exception);  // fc2 vs hidden
    lp = ffnParams(w);
    lp.blobs[6] = randomTensor(rng, {15});
    EXPECT_THROW(cv::tstdepth::TokenFFNLayer::create(lp), cv::Exception);  // dw bias length
}

}}  // namespace
