// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The int8 GEMM for AVX512-VNNI (kernels/int8.hpp): the quantisation of weights and activations
// against hand-computed values, the operand's interleaved layout, the kernel against a double
// evaluation of the same integers (what the hardware is meant to compute: exact integer sums, a
// float32 epilogue), and how far the whole int8 product lands from the float32 one. ctest also
// runs the Kernels_ tests with TSTDEPTH_DISABLE_AVX512=1, where the kernel must not be chosen.
#include "test_precomp.hpp"

#include "../src/kernels/cpu_dispatch.hpp"
#include "../src/kernels/int8.hpp"
#include "test_kernel_helpers.hpp"

#include <cmath>
#include <limits>
#include <vector>

namespace opencv_test { namespace {
namespace kn = cv::tstdepth::kernels;

// Row 0: max |w| 1.27, so scale 0.01 and q = 50, -127, 0, 25 (25.4 rounded); row 1 is all zeros
// (scale 1, q 0); K = 5 pads each row to 8 values with zeros.
TEST(Kernels_Int8Quantize, weights_per_row_match_hand_computed_values)
{
    const float W[2 * 5] = {0.5f, -1.27f, 0.f, 0.254f, 0.1f, 0.f, 0.f, 0.f, 0.f, 0.f};
    const kn::Int8Weights q = kn::quantizeWeightsInt8(W, 2, 5);
    ASSERT_EQ(q.rows, 2);
    ASSERT_EQ(q.K, 5);
    ASSERT_EQ(q.K4, 8);
    ASSERT_EQ(q.q.size(), 16u);
    EXPECT_NEAR(q.scale[0], 0.01f, 1e-9);
    EXPECT_EQ(q.scale[1], 1.f);
    const int expected0[8] = {50, -127, 0, 25, 10, 0, 0, 0};
    for (int k = 0; k < 8; k++)
    {
        EXPECT_EQ(q.q[k], expected0[k]) << "row 0, k " << k;
        EXPECT_EQ(q.q[8 + k], 0) << "row 1, k " << k;
    }
    EXPECT_EQ(q.rowSum[0], 50 - 127 + 25 + 10);
    EXPECT_EQ(q.rowSum[1], 0);
}

TEST(Kernels_Int8Quantize, refuses_weights_that_are_not_finite)
{
    const float W[3] = {0.5f, std::numeric_limits<float>::infinity(), 0.f};
    EXPECT_CV_ERROR(kn::quantizeWeightsInt8(W, 1, 3), "finite");
}

// Codes are round(x / scale) clamped to [-127, 127], plus 128; ties go to even; NaN to the lowest.
TEST(Kernels_Int8Quantize, activation_codes_match_hand_computed_values)
{
    const float inv = 0.5f;  // scale 2
    EXPECT_EQ(kn::quantizeActivationU8(0.f, inv), 128);
    EXPECT_EQ(kn::quantizeActivationU8(3.f, inv), 130);  // 1.5 -> 2
    EXPECT_EQ(kn::quantizeActivationU8(1.f, inv), 128);  // 0.5 -> 0
    EXPECT_EQ(kn::quantizeActivationU8(5.f, inv), 130);  // 2.5 -> 2
    EXPECT_EQ(kn::quantizeActivationU8(-5.f, inv), 126);
    EXPECT_EQ(kn::quantizeActivationU8(1e6f, inv), 255);
    EXPECT_EQ(kn::quantizeActivationU8(-1e6f, inv), 1);
    EXPECT_EQ(kn::quantizeActivationU8(std::numeric_limits<float>::quiet_NaN(), inv), 1);
}

// K = 5 rows of 3 columns: code (k, n) at ((k / 4) * 3 + n) * 4 + k % 4; rows 5-7 read as zero.
TEST(Kernels_Int8Quantize, packs_activations_four_rows_per_column)
{
    std::vector<float> X(5 * 3);
    for (int k = 0; k < 5; k++)
        for (int n = 0; n < 3; n++)
            X[k * 3 + n] = (float)(10 * k + n);  // scale 1: the code is the value + 128
    for (auto pack : {kn::packActivationsU8Reference, kn::packActivationsU8})  // the second: AVX-512 if VNNI
    {
        std::vector<uint8_t> packed(2 * 3 * 4, 0);
        pack(X.data(), 3, 5, 3, 1.f, packed.data());
        for (int k = 0; k < 8; k++)
            for (int n = 0; n < 3; n++)
                EXPECT_EQ(packed[((k / 4) * 3 + n) * 4 + k % 4], k < 5 ? 128 + 10 * k + n : 128)
                    << "k " << k << ", n " << n;
    }
}

// The AVX-512 packing reproduces the reference byte for byte: rounding ties to even, clamping,
// NaN and infinities, column tails of 1-15, K not a multiple of 4, a row stride above the
// columns; and writes nothing past the packed block.
TEST(Kernels_Int8Quantize, vectorised_packing_equals_the_reference)
{
    if (!kn::useVnniKernels())
        GTEST_SKIP() << "no AVX512-VNNI kernels here";
    cv::RNG rng(7);
    const float special[] = {0.5f,
                             1.5f,
                             2.5f,
                             -0.5f,
                             -1.5f,
                             126.5f,
                             127.5f,
                             -127.5f,
                             1e9f,
                             -1e9f,
                             std::numeric_limits<float>::infinity(),
                             -std::numeric_limits<float>::infinity(),
                             std::numeric_limits<float>::quiet_NaN(),
                             0.f,
                             -0.f};
    for (int K : {1, 3, 4, 5, 17})
        for (int columns : {1, 15, 16, 17, 40})
        {
            const size_t ldx = (size_t)columns + 3;
            std::vector<float> X((size_t)K * ldx);
            for (size_t i = 0; i < X.size(); i++)
                X[i] = rng.uniform(0, 4) == 0
                           ? special[rng.uniform(0, (int)(sizeof(special) / sizeof(float)))]
                           : (float)rng.uniform(-200.0, 200.0);
            const size_t bytes = (size_t)((K + 3) / 4) * columns * 4;
            std::vector<uint8_t> ref(bytes + 64, 0xAB), vec(bytes + 64, 0xAB);
            kn::packActivationsU8Reference(X.data(), ldx, K, columns, 1.f, ref.data());
            kn::packActivationsU8Vnni(X.data(), ldx, K, columns, 1.f, vec.data());
            ASSERT_EQ(ref, vec) << "K " << K << ", columns " << columns;
            for (size_t i = bytes; i < vec.size(); i++)
                ASSERT_EQ(vec[i], 0xAB) << "wrote past the block at byte " << i;
        }
}

// rows, K, columns, activation
typedef testing::TestWithParam<std::tuple<int, int, int, int>> Kernels_GemmInt8;

TEST_P(Kernels_GemmInt8, matches_double_evaluation_of_the_integers)
{
    if (!kn::useVnniKernels())
        GTEST_SKIP() << "no AVX512-VNNI kernels here";
    int rows, K, columns, actIndex;
    std::tie(rows, K, columns, actIndex) = GetParam();
    const Activation act = (Activation)actIndex;
    RNG rng(rows * 1000 + K * 10 + columns);
    const std::vector<float> W = randomVector(rng, (size_t)rows * K),
                             X = randomVector(rng, (size_t)K * columns, -3, 3);
    const std::vector<float> bias = randomVector(rng, rows);
    const float xScale = 3.f / 127;
    const kn::Int8Weights q = kn::quantizeWeightsInt8(W.data(), rows, K);
    std::vector<uint8_t> packed((size_t)q.K4 * columns);
    kn::packActivationsU8(X.data(), columns, K, columns, xScale, packed.data());
    // rows row0.. of the weights (as a thread's block of output channels takes them), with a
    // residual on every other shape; output rows 3 floats apart from each other's ends,
    // pre-filled: a write past a row shows up
    const int row0 = rows > 2 ? 1 : 0, n = rows - row0;
    const size_t ldo = columns + 3, ldr = columns + 1;
    const std::vector<float> residual = randomVector(rng, (size_t)n * ldr);
    const bool withResidual = (rows + K) % 2 == 0;
    std::vector<float> out((size_t)n * ldo, 1e30f);
    kn::gemmInt8Vnni(q, row0, n, packed.data(), columns, xScale, bias.data() + row0,
                     withResidual ? residual.data() : nullptr, ldr, out.data(), ldo, act);

    std::vector<double> ref(out.size(), 1e30);
    std::vector<size_t> rowCells;
    for (int i = 0; i < n; i++)
        for (int c = 0; c < columns; c++)
        {
            const int o = row0 + i;
            double s = 0;
            for (int k = 0; k < K; k++)
                s += (double)q.q[(size_t)o * q.K4 + k] *
                     ((int)packed[((k / 4) * columns + c) * 4 + k % 4] - 128);
            ref[i * ldo + c] = activate((double)q.scale[o] * xScale * s + bias[o] +
                                            (withResidual ? residual[i * ldr + c] : 0.0),
                                        act);
            rowCells.push_back(i * ldo + c);
        }
    EXPECT_LE(relativeError(out, ref, rowCells), 1e-6);
    for (int i = 0; i < n; i++)
        for (size_t c = columns; c < ldo; c++)
            ASSERT_EQ(out[i * ldo + c], 1e30f) << "written past row " << i;
}

INSTANTIATE_TEST_CASE_P(
    Tstdepth, Kernels_GemmInt8,
    testing::Values(
        // TST's 1x1 shapes (16 -> 64, 96 -> 32, 160 -> 960 on 300 positions, the head's im2col'd
        // 576 -> 64); rows around the 4-row block (1, 3, 5), K not a multiple of 4 (1, 3, 7),
        // columns around the 16-column vectors and the 64-column block (1, 15, 17, 65)
        std::make_tuple(64, 16, 640, 1), std::make_tuple(32, 96, 97, 2), std::make_tuple(960, 160, 300, 0),
        std::make_tuple(64, 576, 160, 1), std::make_tuple(1, 1, 1, 0), std::make_tuple(3, 3, 15, 1),
        std::make_tuple(5, 7, 17, 2), std::make_tuple(9, 64, 65, 0), std::make_tuple(2, 5, 64, 1)));

// The whole int8 product against the float32 one in double: per-row weights and an activation
// scale that covers the data keep the error near the quantisation step (~1 % of the output's
// scale on random operands); a wrong scale or offset gives errors of order 1.
TEST(Kernels_GemmInt8, stays_within_quantisation_error_of_float32)
{
    if (!kn::useVnniKernels())
        GTEST_SKIP() << "no AVX512-VNNI kernels here";
    const int rows = 64, K = 160, columns = 300;
    RNG rng(11);
    const std::vector<float> W = randomVector(rng, (size_t)rows * K),
                             X = randomVector(rng, (size_t)K * columns, -2, 2);
    const float xScale = 2.f / 127;
    const kn::Int8Weights q = kn::quantizeWeightsInt8(W.data(), rows, K);
    std::vector<uint8_t> packed((size_t)q.K4 * columns);
    kn::packActivationsU8(X.data(), columns, K, columns, xScale, packed.data());
    std::vector<float> out((size_t)rows * columns);
    kn::gemmInt8Vnni(q, 0, rows, packed.data(), columns, xScale, nullptr, nullptr, 0, out.data(), columns,
                     Activation::None);
    std::vector<double> ref(out.size());
    for (int o = 0; o < rows; o++)
        for (int n = 0; n < columns; n++)
        {
            double s = 0;
            for (int k = 0; k < K; k++)
                s += (double)W[(size_t)o * K + k] * X[(size_t)k * columns + n];
            ref[(size_t)o * columns + n] = s;
        }
    const double err = relativeError(out, ref);
    EXPECT_LE(err, 0.02);
    EXPECT_GE(err, 1e-4) << "no quantisation error at all: the product did not run in int8";
}

// pointwiseConvBlock with int8 weights: the activations at the block's own scale (max |x| / 127)
// through the packing and the VNNI kernel, i.e. exactly those two called by hand, and near the
// float32 block; a block holding a NaN runs in float32, so the NaN reaches the output.
TEST(Kernels_GemmInt8, pointwise_block_quantises_at_its_own_scale)
{
    if (!kn::useVnniKernels())
        GTEST_SKIP() << "no AVX512-VNNI kernels here";
    const int cout = 24, cin = 37, columns = 50;
    const size_t inStride = columns + 5, outStride = columns + 2;
    RNG rng(3);
    const std::vector<float> W = randomVector(rng, (size_t)cout * cin), bias = randomVector(rng, cout);
    std::vector<float> X = randomVector(rng, (size_t)cin * inStride, -5, 5);
    const std::vector<float> residual = randomVector(rng, (size_t)cout * outStride);
    const kn::Int8Weights q = kn::quantizeWeightsInt8(W.data(), cout, cin);
    // rows 8.. of the weights, as pointwiseConv's channel split hands them to a thread
    const int row0 = 8, rows = cout - row0;
    const kn::GemmWeights w8 = kn::GemmWeights(W.data(), nullptr, &q).fromRow(row0, cin);
    std::vector<float> out((size_t)rows * outStride), fp32(out.size()), byHand(out.size());
    kn::pointwiseConvBlock(w8, bias.data() + row0, X.data(), inStride, residual.data(), outStride, out.data(),
                           outStride, rows, cin, columns, Activation::ReLU);
    kn::pointwiseConvBlock(W.data() + (size_t)row0 * cin, bias.data() + row0, X.data(), inStride,
                           residual.data(), outStride, fp32.data(), outStride, rows, cin, columns,
                           Activation::ReLU);
    float maxAbs = 0;
    for (int k = 0; k < cin; k++)
        for (int n = 0; n < columns; n++)
            maxAbs = std::max(maxAbs, std::fabs(X[k * inStride + n]));
    EXPECT_EQ(kn::maxAbsVnni(X.data(), inStride, cin, columns), maxAbs);
    std::vector<uint8_t> packed((size_t)q.K4 * columns);
    kn::packActivationsU8Reference(X.data(), inStride, cin, columns, maxAbs / 127, packed.data());
    kn::gemmInt8Vnni(q, row0, rows, packed.data(), columns, maxAbs / 127, bias.data() + row0, residual.data(),
                     outStride, byHand.data(), outStride, Activation::ReLU);
    for (int i = 0; i < rows; i++)
        for (int n = 0; n < columns; n++)
        {
            ASSERT_EQ(out[i * outStride + n], byHand[i * outStride + n]) << i << ", " << n;
            EXPECT_NEAR(out[i * outStride + n], fp32[i * outStride + n], 0.25) << i << ", " << n;
        }
    EXPECT_GT(cv::norm(Mat(out), Mat(fp32), NORM_INF), 1e-4) << "the block did not run in int8";
    X[5 * inStride + 7] = std::numeric_limits<float>::quiet_NaN();
    kn::pointwiseConvBlock(w8, nullptr, X.data(), inStride, nullptr, 0, out.data(), outStride, rows, cin,
                           columns, Activation::None);
    EXPECT_TRUE(std::isnan(out[7])) << "a NaN input must give NaN outputs, as in float32";
    EXPECT_TRUE(std::isnan(kn::maxAbsVnni(X.data(), inStride, cin, columns)));
}

// The block scale's maximum: the largest |x| over K rows of `columns` (every tail length of the
// 64-column unrolling), -0 and negatives by magnitude; +-Inf gives Inf and any NaN gives NaN, so
// that the caller falls back to float32.
TEST(Kernels_GemmInt8, max_abs_is_the_largest_magnitude_and_flags_nan_and_inf)
{
    if (!kn::useVnniKernels())
        GTEST_SKIP() << "no AVX512-VNNI kernels here";
    RNG rng(11);
    for (int columns : {1, 15, 16, 17, 63, 64, 65, 100, 130})
    {
        const int K = 5;
        const size_t ld = columns + 3;
        std::vector<float> X = randomVector(rng, K * ld, -3, 3);
        const int at = (columns * 7) / 10;
        X[3 * ld + at] = -4.5f;  // the largest magnitude, negative
        X[3 * ld + columns] = 100.f;  // past the row's end: not read
        EXPECT_EQ(kn::maxAbsVnni(X.data(), ld, K, columns), 4.5f) << columns;
        X[1 * ld + 0] = -std::numeric_limits<float>::infinity();
        EXPECT_EQ(kn::maxAbsVnni(X.data(), ld, K, columns), std::numeric_limits<float>::infinity())
            << columns;
        X[4 * ld + columns - 1] = -std::numeric_limits<float>::quiet_NaN();
        EXPECT_TRUE(std::isnan(kn::maxAbsVnni(X.data(), ld, K, columns))) << columns;
    }
    const std::vector<float> zeros = {0.f, -0.f, 0.f};
    EXPECT_EQ(kn::maxAbsVnni(zeros.data(), 3, 1, 3), 0.f);
}

// Without AVX-512 (TSTDEPTH_DISABLE_AVX512=1 in ctest's second run) the VNNI kernel is never chosen.
TEST(Kernels_GemmInt8, is_off_without_the_avx512_kernels)
{
    if (!kn::useAvx512Kernels())
        EXPECT_FALSE(kn::useVnniKernels());
    else
        EXPECT_EQ(kn::useVnniKernels(), cv::checkHardwareSupport(CV_CPU_AVX_512VNNI))
            << "built with -mavx512vnni";
}

}}  // namespace
