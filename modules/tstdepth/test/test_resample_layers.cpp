// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth.AdaptiveAvgPoolLike and tstdepth.ResizeBilinearLike against references written here
// from PyTorch's definitions (doc/custom_ops.md §3, §4), plus hand-computed values.
#include "test_layer_helpers.hpp"

#include <cmath>

namespace opencv_test { namespace {
using namespace tstdepth_helpers;

static Mat referencePool(const Mat& x, int h, int w)
{
    const int N = x.size[0], C = x.size[1], H = x.size[2], W = x.size[3];
    Mat out(std::vector<int>{N, C, h, w}, CV_64F);
    for (int p = 0; p < N * C; p++)
        for (int i = 0; i < h; i++)
            for (int j = 0; j < w; j++)
            {
                const int y0 = (int)std::floor((double)i * H / h),
                          y1 = (int)std::ceil((double)(i + 1) * H / h);
                const int x0 = (int)std::floor((double)j * W / w),
                          x1 = (int)std::ceil((double)(j + 1) * W / w);
                double s = 0;
                for (int y = y0; y < y1; y++)
                    for (int xx = x0; xx < x1; xx++)
                        s += x.ptr<float>()[(size_t)p * H * W + y * W + xx];
                out.ptr<double>()[((size_t)p * h + i) * w + j] = s / ((y1 - y0) * (x1 - x0));
            }
    return out;
}

static Mat referenceResize(const Mat& x, int h, int w)
{
    const int N = x.size[0], C = x.size[1], H = x.size[2], W = x.size[3];
    Mat out(std::vector<int>{N, C, h, w}, CV_64F);
    auto source = [](int d, int in, int outSize, int& i0, int& i1, double& f) {
        const double s = std::max((d + 0.5) * in / outSize - 0.5, 0.0);
        i0 = std::min((int)std::floor(s), in - 1);
        i1 = std::min(i0 + 1, in - 1);
        f = s - i0;
    };
    for (int p = 0; p < N * C; p++)
        for (int i = 0; i < h; i++)
            for (int j = 0; j < w; j++)
            {
                int y0, y1, x0, x1;
                double fy, fx;
                source(i, H, h, y0, y1, fy);
                source(j, W, w, x0, x1, fx);
                const float* s = x.ptr<float>() + (size_t)p * H * W;
                const double top = s[y0 * W + x0] * (1 - fx) + s[y0 * W + x1] * fx;
                const double bottom = s[y1 * W + x0] * (1 - fx) + s[y1 * W + x1] * fx;
                out.ptr<double>()[((size_t)p * h + i) * w + j] = top * (1 - fy) + bottom * fy;
            }
    return out;
}

// (N, C, H, W) -> (h, w): the pooling windows and resize steps of TST at the paper's sizes,
// e.g. 1/8 of 240x320 (30x40) to the 8x10 token, 8x10 -> 15x20 in the decoder, x4 to the input.
typedef testing::TestWithParam<std::tuple<std::vector<int>, Size>> ResampleCase;

static void PrintTo(const std::tuple<std::vector<int>, Size>& c, std::ostream* os)
{
    const std::vector<int>& s = std::get<0>(c);
    *os << s[0] << "x" << s[1] << "x" << s[2] << "x" << s[3] << "_to_" << std::get<1>(c).height << "x"
        << std::get<1>(c).width;
}

const auto resampleCases = testing::Values(std::make_tuple(std::vector<int>{1, 64, 30, 40}, Size(10, 8)),
                                           std::make_tuple(std::vector<int>{1, 128, 15, 20}, Size(10, 8)),
                                           std::make_tuple(std::vector<int>{2, 3, 60, 80}, Size(20, 15)),
                                           std::make_tuple(std::vector<int>{1, 5, 8, 10}, Size(20, 15)),
                                           std::make_tuple(std::vector<int>{3, 2, 7, 9}, Size(4, 3)),
                                           std::make_tuple(std::vector<int>{1, 1, 60, 80}, Size(320, 240)),
                                           std::make_tuple(std::vector<int>{1, 2, 3, 4}, Size(3, 5)),
                                           std::make_tuple(std::vector<int>{1, 2, 1, 1}, Size(6, 5)));

typedef ResampleCase AdaptiveAvgPoolLike;
TEST_P(AdaptiveAvgPoolLike, matches_pytorch_definition)
{
    RNG rng(17);
    const Mat x = randomTensor(rng, std::get<0>(GetParam()));
    const Size to = std::get<1>(GetParam());
    const Mat ref = randomTensor(rng, {1, 1, to.height, to.width});
    const Mat out = runLayer(cv::tstdepth::AdaptiveAvgPoolLikeLayer::kType, dnn::LayerParams(), {x, ref});
    ASSERT_EQ(dnn::shape(out), dnn::shape(x.size[0], x.size[1], to.height, to.width));
    EXPECT_LE(relativeError(out, referencePool(x, to.height, to.width)), 1e-6);
}
INSTANTIATE_TEST_CASE_P(Tstdepth, AdaptiveAvgPoolLike, resampleCases);

typedef ResampleCase ResizeBilinearLike;
TEST_P(ResizeBilinearLike, matches_pytorch_definition)
{
    RNG rng(19);
    const Mat x = randomTensor(rng, std::get<0>(GetParam()));
    const Size to = std::get<1>(GetParam());
    const Mat ref = randomTensor(rng, {2, 7, to.height, to.width});  // only H x W of ref matter
    const Mat out = runLayer(cv::tstdepth::ResizeBilinearLikeLayer::kType, dnn::LayerParams(), {x, ref});
    ASSERT_EQ(dnn::shape(out), dnn::shape(x.size[0], x.size[1], to.height, to.width));
    EXPECT_LE(relativeError(out, referenceResize(x, to.height, to.width)), 1e-6);
}
INSTANTIATE_TEST_CASE_P(Tstdepth, ResizeBilinearLike, resampleCases);

typedef ResampleCase ResizeBilinearLikeResidual;
TEST_P(ResizeBilinearLikeResidual, adds_the_reference)
{
    RNG rng(23);
    const Mat x = randomTensor(rng, std::get<0>(GetParam()));
    const Size to = std::get<1>(GetParam());
    const Mat ref = randomTensor(rng, {x.size[0], x.size[1], to.height, to.width});
    dnn::LayerParams lp;
    lp.set("residual", 1);
    const Mat out = runLayer(cv::tstdepth::ResizeBilinearLikeLayer::kType, lp, {x, ref});
    Mat expected = referenceResize(x, to.height, to.width), ref64;
    ref.convertTo(ref64, CV_64F);
    expected += ref64;
    ASSERT_EQ(dnn::shape(out), dnn::shape(ref));
    EXPECT_LE(relativeError(out, expected), 1e-6);
}
INSTANTIATE_TEST_CASE_P(Tstdepth, ResizeBilinearLikeResidual, resampleCases);

TEST(AdaptiveAvgPoolLike, overlapping_windows_hand_computed)
{
    // 5 columns -> 2: windows [0, 3) and [2, 5) share column 2 (PyTorch's floor/ceil bounds).
    const float data[] = {1, 2, 3, 4, 5};
    const Mat x = Mat(std::vector<int>{1, 1, 1, 5}, CV_32F, (void*)data).clone();
    const Mat out = runLayer(cv::tstdepth::AdaptiveAvgPoolLikeLayer::kType, dnn::LayerParams(),
                             {x, Mat(std::vector<int>{1, 1, 1, 2}, CV_32F, Scalar(0))});
    EXPECT_FLOAT_EQ(out.ptr<float>()[0], 2.f);
    EXPECT_FLOAT_EQ(out.ptr<float>()[1], 4.f);
}

TEST(ResizeBilinearLike, half_pixel_centers_hand_computed)
{
    // 2 -> 4 columns: source x = (d + 0.5) / 2 - 0.5 = -0.25 (clamped to 0), 0.25, 0.75, 1.25.
    const float data[] = {0, 8};
    const Mat x = Mat(std::vector<int>{1, 1, 1, 2}, CV_32F, (void*)data).clone();
    const Mat out = runLayer(cv::tstdepth::ResizeBilinearLikeLayer::kType, dnn::LayerParams(),
                             {x, Mat(std::vector<int>{1, 1, 1, 4}, CV_32F, Scalar(0))});
    const float expected[] = {0, 2, 6, 8};
    for (int i = 0; i < 4; i++)
        EXPECT_FLOAT_EQ(out.ptr<float>()[i], expected[i]) << i;
}

TEST(ResampleLayers, errors_are_exceptions)
{
    RNG rng(1);
    const Mat x = randomTensor(rng, {1, 2, 4, 4});
    for (const char* type :
         {cv::tstdepth::AdaptiveAvgPoolLikeLayer::kType, cv::tstdepth::ResizeBilinearLikeLayer::kType})
    {
        EXPECT_THROW(runLayer(type, dnn::LayerParams(), {x}), cv::Exception) << type;
        EXPECT_THROW(runLayer(type, dnn::LayerParams(), {x, randomTensor(rng, {2, 2, 2})}), cv::Exception)
            << type;
    }
    // residual = 1 needs a reference with the input's N and C
    dnn::LayerParams lp;
    lp.set("residual", 1);
    const char* resize = cv::tstdepth::ResizeBilinearLikeLayer::kType;
    EXPECT_THROW(runLayer(resize, lp, {x, randomTensor(rng, {1, 3, 8, 8})}), cv::Exception);
    EXPECT_THROW(runLayer(resize, lp, {x, randomTensor(rng, {2, 2, 8, 8})}), cv::Exception);
    EXPECT_NO_THROW(runLayer(resize, lp, {x, randomTensor(rng, {1, 2, 8, 8})}));
}

}}  // namespace
