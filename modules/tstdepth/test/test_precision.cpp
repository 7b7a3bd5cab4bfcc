// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// PRECISION_BF16 (layers.hpp): the bfloat16 rounding and packing against hand-computed values,
// the BF16 GEMM against a double-precision product of the bf16-rounded operands (what the
// hardware is meant to compute: exact bf16 products, float32 sums), the Winograd and im2col
// convolutions in BF16 against the float32 convolution in double, and the switch on whole
// networks: close to float32, not equal to it, exactly float32 again when switched back, and the
// errors for unknown precisions and CPUs without AVX512-BF16. ctest also runs the Kernels_ tests
// with TSTDEPTH_DISABLE_AVX512=1, where BF16 must be refused.
#include "test_precomp.hpp"

#include "../src/kernels/bf16.hpp"
#include "../src/kernels/conv_gemm.hpp"
#include "../src/kernels/cpu_dispatch.hpp"
#include "../src/kernels/pointwise_conv.hpp"
#include "../src/kernels/winograd_conv.hpp"
#include "test_kernel_helpers.hpp"

#include <cmath>
#include <limits>
#include <thread>
#include <vector>

namespace opencv_test { namespace {
namespace kn = cv::tstdepth::kernels;

static float bf16Rounded(float v)
{
    return kn::bf16ToFloat(kn::roundToBf16(v));
}

// bfloat16 keeps float32's sign and exponent and 7 mantissa bits: 1 + 2^-8 lies halfway between
// 1 (0x3F80) and 1 + 2^-7 (0x3F81) and goes to the even one; 1 + 3 * 2^-8 lies halfway between
// 0x3F81 and 0x3F82 and goes to 0x3F82; just above a half rounds up.
TEST(Kernels_Bf16, rounds_to_nearest_even_like_the_cpu)
{
    EXPECT_EQ(kn::roundToBf16(1.f), 0x3F80);
    EXPECT_EQ(kn::roundToBf16(-2.f), 0xC000);
    EXPECT_EQ(kn::roundToBf16(1.f + std::ldexp(1.f, -8)), 0x3F80);
    EXPECT_EQ(kn::roundToBf16(1.f + 3 * std::ldexp(1.f, -8)), 0x3F82);
    EXPECT_EQ(kn::roundToBf16(1.f + std::ldexp(1.f, -8) + std::ldexp(1.f, -20)), 0x3F81);
    EXPECT_EQ(kn::bf16ToFloat(0x3F81), 1.f + std::ldexp(1.f, -7));
    EXPECT_TRUE(std::isnan(kn::bf16ToFloat(kn::roundToBf16(std::numeric_limits<float>::quiet_NaN()))));
    EXPECT_EQ(kn::bf16ToFloat(kn::roundToBf16(std::numeric_limits<float>::infinity())),
              std::numeric_limits<float>::infinity());
}

TEST(Kernels_Bf16, packs_pairs_along_the_inner_dimension_with_a_zero_for_odd_K)
{
    const float W[2 * 3] = {1.f,  2.f,  3.f,  // row 0
                            -1.f, 0.5f, 4.f};  // row 1
    const std::vector<uint32_t> p = kn::packBf16Pairs(W, 2, 3);
    ASSERT_EQ(p.size(), 4u);  // 2 rows x 2 pairs
    EXPECT_EQ(p[0], 0x3F80u | (0x4000u << 16));  // (1, 2)
    EXPECT_EQ(p[1], 0x4040u);  // (3, 0)
    EXPECT_EQ(p[2], 0xBF80u | (0x3F00u << 16));  // (-1, 0.5)
    EXPECT_EQ(p[3], 0x4080u);  // (4, 0)
}

// cout, cin, columns, activation, with residual
typedef testing::TestWithParam<std::tuple<int, int, int, int, bool>> Kernels_GemmBf16;

// The reference multiplies the bf16-rounded operands in double; the kernel's only other error is
// its float32 summation (~1e-6 relative here). A weight pair in the wrong order, a column of the
// panel shifted or a chunk of the inner dimension lost gives errors of order 1e-2 .. 1.
TEST_P(Kernels_GemmBf16, matches_double_product_of_the_rounded_operands)
{
    if (!kn::useBf16Kernels())
        GTEST_SKIP() << "this CPU (or build) has no AVX512-BF16";
    int cout, cin, columns, actIndex;
    bool withResidual;
    std::tie(cout, cin, columns, actIndex, withResidual) = GetParam();
    const Activation act = (Activation)actIndex;
    RNG rng(cout * 1000 + cin * 10 + columns);
    const size_t inStride = columns + 3, outStride = columns + 5;
    const std::vector<float> W = randomVector(rng, (size_t)cout * cin, -1.f, 1.f);
    const std::vector<float> in = randomVector(rng, cin * inStride, -2.f, 2.f);
    const std::vector<float> bias = randomVector(rng, cout, -1.f, 1.f);
    const std::vector<float> residual = randomVector(rng, cout * outStride, -1.f, 1.f);
    const std::vector<uint32_t> Wp = kn::packBf16Pairs(W.data(), cout, cin);
    const float sentinel = -12345.f;
    std::vector<float> out(cout * outStride, sentinel);
    kn::pointwiseConvBlock(kn::GemmWeights(W.data(), Wp.data()), bias.data(), in.data(), inStride,
                           withResidual ? residual.data() : nullptr, outStride, out.data(), outStride, cout,
                           cin, columns, act);

    std::vector<double> ref(out.size(), sentinel);
    for (int o = 0; o < cout; o++)
        for (int x = 0; x < columns; x++)
        {
            double s = bias[o] + (withResidual ? residual[o * outStride + x] : 0.0);
            for (int c = 0; c < cin; c++)
                s += (double)bf16Rounded(W[(size_t)o * cin + c]) * bf16Rounded(in[c * inStride + x]);
            ref[o * outStride + x] = activate(s, act);
        }
    EXPECT_LE(relativeError(out, ref), 1e-5);  // the padding between rows must stay the sentinel too
}

INSTANTIATE_TEST_CASE_P(
    Tstdepth, Kernels_GemmBf16,
    testing::Values(
        // TST's expand (cin 16) and project shapes; odd cin (a lone last row), cin past the 512-row
        // panel chunk (also odd), output channels 1, 2, 3 (wide panels), 5 and 17 (partial 8-row
        // blocks), positions 1, 15, 17, 33 (vector edges)
        std::make_tuple(64, 16, 640, 1, false), std::make_tuple(32, 96, 97, 0, true),
        std::make_tuple(16, 1153, 45, 2, false), std::make_tuple(24, 513, 32, 2, true),
        std::make_tuple(1, 577, 300, 0, false), std::make_tuple(2, 64, 129, 2, false),
        std::make_tuple(3, 7, 50, 1, true), std::make_tuple(5, 1, 33, 2, true),
        std::make_tuple(17, 300, 31, 0, false), std::make_tuple(8, 3, 1, 0, false),
        std::make_tuple(8, 40, 15, 1, true), std::make_tuple(9, 41, 17, 0, true)));

// A last block of 1-3 output channels under more (cout % 8 < 4, cout >= 4) multiplies a panel made
// 2 vectors wide; it must not read past it. Run on a thread of its own, whose scratch panel is
// allocated for exactly this call, so that AddressSanitizer (the CI's ASan run) sees any read
// past the panel; the values are checked as above.
TEST(Kernels_GemmBf16, tail_row_blocks_read_only_their_panel)
{
    if (!kn::useBf16Kernels())
        GTEST_SKIP() << "this CPU (or build) has no AVX512-BF16";
    for (const int cout : {5, 9, 17})
    {
        const int cin = 1 + cout % 3, columns = 33;
        RNG rng(cout);
        const std::vector<float> W = randomVector(rng, (size_t)cout * cin, -1.f, 1.f);
        const std::vector<float> in = randomVector(rng, (size_t)cin * columns, -2.f, 2.f);
        const std::vector<uint32_t> Wp = kn::packBf16Pairs(W.data(), cout, cin);
        std::vector<float> out((size_t)cout * columns);
        std::thread([&] {
            kn::pointwiseConvBlock(kn::GemmWeights(W.data(), Wp.data()), nullptr, in.data(), columns, nullptr,
                                   0, out.data(), columns, cout, cin, columns);
        }).join();
        std::vector<double> ref(out.size());
        for (int o = 0; o < cout; o++)
            for (int x = 0; x < columns; x++)
                for (int c = 0; c < cin; c++)
                    ref[(size_t)o * columns + x] += (double)bf16Rounded(W[(size_t)o * cin + c]) *
                                                    bf16Rounded(in[(size_t)c * columns + x]);
        EXPECT_LE(relativeError(out, ref), 1e-5) << "cout " << cout;
    }
}

// pointwiseConv's split by output channels (few positions) hands each thread its rows of the
// bf16 pairs (GemmWeights::fromRow): a wrong offset there gives a wrong row block.
TEST(Kernels_GemmBf16, row_split_over_threads_matches_the_single_block)
{
    if (!kn::useBf16Kernels())
        GTEST_SKIP() << "this CPU (or build) has no AVX512-BF16";
    const int cout = 203, cin = 301, positions = 100;
    RNG rng(3);
    const std::vector<float> W = randomVector(rng, (size_t)cout * cin, -0.2f, 0.2f);
    const std::vector<float> in = randomVector(rng, (size_t)cin * positions, -2.f, 2.f);
    const std::vector<float> bias = randomVector(rng, cout, -1.f, 1.f);
    const std::vector<uint32_t> Wp = kn::packBf16Pairs(W.data(), cout, cin);
    const kn::GemmWeights weights(W.data(), Wp.data());
    std::vector<float> split((size_t)cout * positions), whole(split.size());
    kn::pointwiseConv(weights, bias.data(), in.data(), nullptr, split.data(), cout, cin, positions);
    kn::pointwiseConvBlock(weights, bias.data(), in.data(), positions, nullptr, 0, whole.data(), positions,
                           cout, cin, positions);
    EXPECT_EQ(cv::norm(Mat(split), Mat(whole), NORM_INF), 0.0);
}

// A 3x3 convolution in BF16 against the float32 one in double. Rounding both operands to 8
// significant bits gives ~2^-9 relative error per product; over sums of hundreds of random-sign
// products the output error is ~1e-3 of its scale (measured 2.2e-3 here). Bounded at 1e-2; a
// float32 result (no BF16 at all, ~1e-6) is caught by the lower bound. Winograd stays float32
// even with bf16 weights: in BF16 its transforms made errors of 5.5e-2 on this case.
TEST(Kernels_ConvBf16, im2col_within_bf16_rounding_and_winograd_stays_float32)
{
    if (!kn::useBf16Kernels())
        GTEST_SKIP() << "this CPU (or build) has no AVX512-BF16";
    const int cin = 64, cout = 32, h = 30, w = 44;
    ASSERT_TRUE(kn::winogradPays(cin, cout, h, w));
    RNG rng(11);
    const std::vector<float> in = randomVector(rng, (size_t)cin * h * w, -2.f, 2.f);
    const std::vector<float> W = randomVector(rng, (size_t)cout * cin * 9, -0.2f, 0.2f);
    const std::vector<float> bias = randomVector(rng, cout, -1.f, 1.f);
    std::vector<const float*> planes;
    for (int c = 0; c < cin; c++)
        planes.push_back(in.data() + (size_t)c * h * w);
    const std::vector<double> ref =
        convReference(in, W, bias, cin, cout, h, w, 3, 1, Activation::None, false);
    const std::vector<float> U = kn::winogradFilters3x3(W.data(), cout, cin);
    const std::vector<uint32_t> Wp = kn::packBf16Pairs(W.data(), cout, cin * 9);
    const kn::GemmWeights bf16(W.data(), Wp.data());
    std::vector<float> im2col(ref.size()), winoBf16(ref.size()), winoFp32(ref.size());
    kn::convKxK(planes.data(), cin, h, w, 3, 1, bf16, bias.data(), cout, im2col.data(), Activation::None);
    kn::convKxK(planes.data(), cin, h, w, 3, 1, bf16, bias.data(), cout, winoBf16.data(), Activation::None,
                U.data());
    kn::convKxK(planes.data(), cin, h, w, 3, 1, W.data(), bias.data(), cout, winoFp32.data(),
                Activation::None, U.data());
    const double err = relativeError(im2col, ref);
    std::cout << "    BF16 im2col vs the float32 convolution: " << err << "\n";
    EXPECT_LE(err, 1e-2);
    EXPECT_GT(err, 1e-4);
    EXPECT_EQ(cv::norm(Mat(winoBf16), Mat(winoFp32), NORM_INF), 0.0);
}

static dnn::Net bundledNet()
{
    return tstdepth::readModel(bundledModelPath("tst.onnx"));
}

TEST(Tstdepth_Precision, unknown_values_and_empty_networks_are_refused)
{
    dnn::Net net = bundledNet();
    EXPECT_THROW(tstdepth::setPrecision(net, 3), cv::Exception);
    EXPECT_THROW(tstdepth::setPrecision(net, -1), cv::Exception);
    EXPECT_FALSE(tstdepth::isPrecisionSupported(7));
    EXPECT_TRUE(tstdepth::isPrecisionSupported(tstdepth::PRECISION_FP32));
    dnn::Net empty;
    EXPECT_THROW(tstdepth::setPrecision(empty, tstdepth::PRECISION_FP32), cv::Exception);
    tstdepth::DepthEstimator::Params params;
    params.precision = 5;
    EXPECT_THROW(tstdepth::DepthEstimator::create(bundledModelPath("tst.onnx"), params), cv::Exception);
}

// Where the CPU cannot run `precision`, setPrecision and DepthEstimator::create refuse it with a
// message naming what is missing (`needs`).
static void expectRefusedNaming(int precision, const std::string& needs)
{
    dnn::Net net = bundledNet();
    try
    {
        tstdepth::setPrecision(net, precision);
        ADD_FAILURE() << "setPrecision(" << precision << ") did not throw";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.msg.find(needs), std::string::npos) << e.msg;
    }
    tstdepth::DepthEstimator::Params params;
    params.precision = precision;
    EXPECT_THROW(tstdepth::DepthEstimator::create(bundledModelPath("tst.onnx"), params), cv::Exception);
}

// Named Kernels_ so that the TSTDEPTH_DISABLE_AVX512=1 run of ctest (no BF16 kernels) runs it.
TEST(Kernels_Bf16, refused_with_a_clear_error_where_the_cpu_cannot_run_it)
{
    if (tstdepth::isPrecisionSupported(tstdepth::PRECISION_BF16))
        GTEST_SKIP() << "this CPU runs BF16 (the refusal is tested under TSTDEPTH_DISABLE_AVX512=1)";
    expectRefusedNaming(tstdepth::PRECISION_BF16, "AVX512-BF16");
}

// The bundled models on random input at two sizes (the blocking differs with the maps: row
// bands, whole-map expands, channel splits): a reduced precision moves the depth by at most
// maxTol / meanTol metres (the head's sigmoid * max_depth), switching back gives float32's result
// bit for bit, and the precision twice gives the same result (no state between runs).
static void expectCloseToFp32AndSwitchingBack(int precision, const char* name, double maxTol, double meanTol)
{
    for (const char* model : {"tst.onnx", "tst-s.onnx"})
        for (const Size size : {Size(320, 240), Size(640, 192)})
        {
            SCOPED_TRACE(cv::format("%s %dx%d", model, size.height, size.width));
            dnn::Net net = tstdepth::readModel(bundledModelPath(model));
            Mat blob(std::vector<int>{1, 3, size.height, size.width}, CV_32F);
            RNG rng(5);
            rng.fill(blob, RNG::UNIFORM, -2, 2);
            net.setInput(blob);
            const Mat fp32 = net.forward().clone();
            tstdepth::setPrecision(net, precision);
            const Mat low = net.forward().clone();
            const Mat lowAgain = net.forward().clone();
            tstdepth::setPrecision(net, tstdepth::PRECISION_FP32);
            const Mat fp32Again = net.forward().clone();

            const double maxDiff = cv::norm(fp32, low, NORM_INF);
            const double meanDiff = cv::norm(fp32, low, NORM_L1) / fp32.total();
            std::cout << "    " << model << " " << size.height << "x" << size.width << " " << name
                      << " vs FP32: max " << maxDiff << " m, mean " << meanDiff << " m\n";
            EXPECT_GT(maxDiff, 0.0) << name << " gave float32's result: the switch did nothing";
            EXPECT_LE(maxDiff, maxTol);
            EXPECT_LE(meanDiff, meanTol);
            EXPECT_EQ(cv::norm(low, lowAgain, NORM_INF), 0.0);
            EXPECT_EQ(cv::norm(fp32, fp32Again, NORM_INF), 0.0);
        }
}

// BF16: measured here max 10-24 mm, mean 1.8-6.5 mm (2026-12-22; the v2 TST-S at 192x640 the
// largest, 2.7 mm mean with the v1 weights). What d1 may lose is tested on held-out frames
// (test_bundled_models.cpp).
TEST(Tstdepth_Precision, bf16_network_is_close_to_fp32_and_switches_back_exactly)
{
    if (!tstdepth::isPrecisionSupported(tstdepth::PRECISION_BF16))
        GTEST_SKIP() << "this CPU has no AVX512-BF16";
    expectCloseToFp32AndSwitchingBack(tstdepth::PRECISION_BF16, "BF16", 0.05, 0.01);
}

// INT8: measured here (2026-12-20) max 34-51 mm, mean 9-12 mm; with the v2 TST-S (2026-12-22) max 55-77 mm, mean 10-19 mm.
TEST(Tstdepth_Precision, int8_network_is_close_to_fp32_and_switches_back_exactly)
{
    if (!tstdepth::isPrecisionSupported(tstdepth::PRECISION_INT8))
        GTEST_SKIP() << "this CPU has no AVX512-VNNI";
    expectCloseToFp32AndSwitchingBack(tstdepth::PRECISION_INT8, "INT8", 0.15, 0.03);
}

// Named Kernels_ so that the TSTDEPTH_DISABLE_AVX512=1 run of ctest (no VNNI kernels) runs it.
TEST(Kernels_Int8, refused_with_a_clear_error_where_the_cpu_cannot_run_it)
{
    if (tstdepth::isPrecisionSupported(tstdepth::PRECISION_INT8))
        GTEST_SKIP() << "this CPU runs INT8 (the refusal is tested under TSTDEPTH_DISABLE_AVX512=1)";
    expectRefusedNaming(tstdepth::PRECISION_INT8, "PRECISION_INT8 needs a CPU with AVX512-VNNI");
}

// DepthEstimator::Params::precision reaches the network's layers.
static void expectEstimatorSelects(int precision, double maxTol)
{
    const std::string model = bundledModelPath("tst.onnx");
    Mat image(240, 320, CV_8UC3);
    RNG rng(9);
    rng.fill(image, RNG::UNIFORM, 0, 256);
    tstdepth::DepthEstimator::Params params;
    Mat fp32, low;
    tstdepth::DepthEstimator::create(model, params)->estimate(image, fp32);
    params.precision = precision;
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(model, params);
    EXPECT_EQ(est->getParams().precision, precision);
    est->estimate(image, low);
    const double maxDiff = cv::norm(fp32, low, NORM_INF);
    EXPECT_GT(maxDiff, 0.0);
    EXPECT_LE(maxDiff, maxTol);
}

TEST(Tstdepth_Precision, estimator_params_select_bf16)
{
    if (!tstdepth::isPrecisionSupported(tstdepth::PRECISION_BF16))
        GTEST_SKIP() << "this CPU has no AVX512-BF16";
    expectEstimatorSelects(tstdepth::PRECISION_BF16, 0.05);
}

TEST(Tstdepth_Precision, estimator_params_select_int8)
{
    if (!tstdepth::isPrecisionSupported(tstdepth::PRECISION_INT8))
        GTEST_SKIP() << "this CPU has no AVX512-VNNI";
    expectEstimatorSelects(tstdepth::PRECISION_INT8, 0.15);
}

}}  // namespace
