// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The compute kernels under the fused layers, each against a double-precision loop written here:
// the GEMM of the 1x1 convolutions (pointwiseConvBlock: AVX-512 micro-kernel or Eigen), the
// dense k x k convolution (convKxK: im2col, or a direct kernel for cout < 8), Winograd F(4x4, 3x3)
// (the direct kernel and Winograd in AVX-512 and in universal intrinsics, both checked on every
// CPU) and the depthwise convolution (depthwiseConvRows). The shapes are the edges of their blocking: output
// channels around the 8-row block, positions around the 16/32-float vectors, inner dimensions past
// the 256 chunk, rows around the 4- and 2-row blocks, widths under one vector, strided operands.
// ctest runs this file twice: as it is (AVX-512 where the CPU has it) and with
// TSTDEPTH_DISABLE_AVX512=1 (the AVX2 / Eigen path).
#include "test_precomp.hpp"

#include "../src/kernels/conv_gemm.hpp"
#include "../src/kernels/depthwise_conv.hpp"
#include "../src/kernels/pointwise_conv.hpp"
#include "../src/kernels/softmax.hpp"
#include "../src/runtime/runtime.hpp"
#include "../src/kernels/winograd_conv.hpp"
#include "../src/kernels/winograd_tiles.hpp"
#include "../src/kernels/cpu_dispatch.hpp"
#include "test_kernel_helpers.hpp"

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

namespace opencv_test { namespace {
using cv::tstdepth::kernels::Activation;

// cout, cin, columns, activation, with bias, with residual
typedef testing::TestWithParam<std::tuple<int, int, int, int, bool, bool>> Kernels_PointwiseConvBlock;

// The GEMM `gemm` (pointwiseConvBlock's signature) on the shape `param` against double loops.
template <typename Gemm>
static void checkGemmBlock(const std::tuple<int, int, int, int, bool, bool>& param, Gemm gemm)
{
    int cout, cin, columns, actIndex;
    bool withBias, withResidual;
    std::tie(cout, cin, columns, actIndex, withBias, withResidual) = param;
    const Activation act = (Activation)actIndex;
    RNG rng(cout * 1000 + cin * 10 + columns);
    // Strided operands (the fused layers pass row tiles of larger planes): rows longer than used.
    const size_t inStride = columns + 7, outStride = columns + 5, resStride = columns + 3;
    const std::vector<float> W = randomVector(rng, (size_t)cout * cin);
    const std::vector<float> in = randomVector(rng, cin * inStride, -2.f, 2.f);
    const std::vector<float> bias = randomVector(rng, cout), residual = randomVector(rng, cout * resStride);
    const float sentinel = -12345.f;
    std::vector<float> out(cout * outStride, sentinel);

    gemm(W.data(), withBias ? bias.data() : nullptr, in.data(), inStride,
         withResidual ? residual.data() : nullptr, resStride, out.data(), outStride, cout, cin, columns, act);

    std::vector<double> ref(out.size(), sentinel);
    std::vector<size_t> where;
    for (int o = 0; o < cout; o++)
        for (int x = 0; x < columns; x++)
        {
            double s = withBias ? bias[o] : 0.0;
            for (int c = 0; c < cin; c++)
                s += (double)W[(size_t)o * cin + c] * in[c * inStride + x];
            if (withResidual)
                s += residual[o * resStride + x];
            ref[o * outStride + x] = activate(s, act);
            where.push_back(o * outStride + x);
        }
    EXPECT_LE(relativeError(out, ref, where), 1e-5);
    for (int o = 0; o < cout; o++)  // the padding between rows is not written
        for (size_t x = columns; x < outStride; x++)
            ASSERT_EQ(out[o * outStride + x], sentinel) << "row " << o << " column " << x;
}

TEST_P(Kernels_PointwiseConvBlock, matches_double_precision_reference)
{
    checkGemmBlock(GetParam(), [](const float* W, const float* bias, const float* in, size_t inStride,
                                  const float* residual, size_t resStride, float* out, size_t outStride,
                                  int cout, int cin, int columns, Activation act) {
        cv::tstdepth::kernels::pointwiseConvBlock(W, bias, in, inStride, residual, resStride, out, outStride,
                                                  cout, cin, columns, act);
    });
}

// The universal-intrinsics GEMM itself, whatever pointwiseConvBlock picks on this CPU (it runs
// there only without AVX-512 and with TSTDEPTH_GEMM=universal).
TEST_P(Kernels_PointwiseConvBlock, universal_intrinsics_gemm_matches_double_precision_reference)
{
    checkGemmBlock(GetParam(), [](const float* W, const float* bias, const float* in, size_t inStride,
                                  const float* residual, size_t resStride, float* out, size_t outStride,
                                  int cout, int cin, int columns, Activation act) {
        cv::tstdepth::kernels::gemmUniversal(W, in, inStride, out, outStride, cout, cin, columns, bias,
                                             residual, resStride, act);
    });
}

// The universal-intrinsics kernels run at the full vector width of the best build the CPU can run
// (kernels/universal_intrinsics.hpp, kernel_dispatch.hpp): the baseline's (256-bit in an AVX2
// build, NEON on ARM64), or a dispatched AVX2 or AVX-512 build where the CPU has the set (and,
// for AVX-512, the AVX-512 kernels are on).
TEST(Kernels_UniversalIntrinsics, run_at_the_width_of_the_best_build_the_cpu_runs)
{
    const std::string isa = cv::tstdepth::kernels::universalIntrinsicsIsa();
    const int lanes = cv::tstdepth::kernels::universalIntrinsicsLanes();
    namespace kn = cv::tstdepth::kernels;
    const char* gemm = kn::useAvx512Kernels()
                           ? (kn::useBf16Kernels() ? "AVX-512 (BF16 available)" : "AVX-512")
                       : kn::useUniversalGemm() ? "universal intrinsics"
                                                : "Eigen";
    std::cout << "[ KERNELS  ] universal intrinsics: " << isa << ", " << lanes
              << " floats per vector; AVX-512 kernels " << (kn::useAvx512Kernels() ? "on" : "off")
              << "; 1x1 GEMM: " << gemm << "; dispatched builds: [" << TSTDEPTH_EXPECTED_DISPATCHED_SETS
              << "]" << std::endl;
    // what CMake built (TSTDEPTH_CPU_BASELINE or OpenCV's CPU_BASELINE / CPU_DISPATCH, the target
    // processor) and what this CPU offers
    const std::string dispatched = std::string(" ") + TSTDEPTH_EXPECTED_DISPATCHED_SETS + " ";
    std::string expected = TSTDEPTH_EXPECTED_UNIVERSAL_ISA;
    if (dispatched.find(" AVX2 ") != std::string::npos && cv::checkHardwareSupport(CV_CPU_AVX2) &&
        cv::checkHardwareSupport(CV_CPU_FMA3))
        expected = "AVX2";
    if (dispatched.find(" AVX512_SKX ") != std::string::npos && kn::useAvx512Kernels())
        expected = "AVX-512";
    if (expected == "NATIVE")  // -march=native: whatever this machine has
        EXPECT_TRUE(isa == "AVX-512" || isa == "AVX2" || isa == "SSE2" || isa == "NEON") << isa;
    else
        EXPECT_EQ(isa, expected);
    EXPECT_EQ(lanes, isa == "AVX-512" ? 16 : isa == "AVX2" ? 8 : 4);
}

INSTANTIATE_TEST_CASE_P(
    Tstdepth, Kernels_PointwiseConvBlock,
    testing::Values(
        // the TST shapes: expand (small cin), project, the im2col'd 3x3s (cin past the 256 chunk)
        std::make_tuple(64, 16, 640, 1, true, false), std::make_tuple(32, 96, 97, 0, true, true),
        std::make_tuple(64, 576, 160, 1, true, false), std::make_tuple(16, 1152, 45, 2, true, false),
        // output channels 1, 2, 3 (wide column blocks), 5, 9 and 17 (a partial 8-row block)
        std::make_tuple(1, 576, 300, 0, true, false), std::make_tuple(2, 64, 129, 2, false, false),
        std::make_tuple(3, 70, 50, 1, true, true), std::make_tuple(5, 8, 33, 2, true, true),
        std::make_tuple(9, 40, 77, 1, false, true), std::make_tuple(17, 300, 31, 0, true, false),
        // positions 1, 15, 16, 17, 32 (vector edges), cin 1 and 257 (one past the chunk)
        std::make_tuple(8, 1, 1, 0, true, false), std::make_tuple(8, 3, 15, 2, true, true),
        std::make_tuple(8, 257, 16, 1, true, false), std::make_tuple(16, 24, 17, 0, false, false),
        std::make_tuple(24, 513, 32, 2, true, true)));

// cout, cin, positions, with residual: pointwiseConv, the threaded 1x1 conv over whole planes
typedef testing::TestWithParam<std::tuple<int, int, int, bool>> Kernels_PointwiseConv;

TEST_P(Kernels_PointwiseConv, matches_double_precision_reference_on_either_split)
{
    int cout, cin, positions;
    bool withResidual;
    std::tie(cout, cin, positions, withResidual) = GetParam();
    RNG rng(cout * 7 + cin * 3 + positions);
    const std::vector<float> W = randomVector(rng, (size_t)cout * cin, -0.2f, 0.2f);
    const std::vector<float> in = randomVector(rng, (size_t)cin * positions, -2.f, 2.f);
    const std::vector<float> bias = randomVector(rng, cout);
    const std::vector<float> residual = randomVector(rng, (size_t)cout * positions);
    std::vector<float> out((size_t)cout * positions, -12345.f);
    cv::tstdepth::kernels::pointwiseConv(W.data(), bias.data(), in.data(),
                                         withResidual ? residual.data() : nullptr, out.data(), cout, cin,
                                         positions, Activation::ReLU6);
    std::vector<double> ref(out.size());
    for (int o = 0; o < cout; o++)
        for (int x = 0; x < positions; x++)
        {
            double v = bias[o] + (withResidual ? residual[(size_t)o * positions + x] : 0.0);
            for (int c = 0; c < cin; c++)
                v += (double)W[(size_t)o * cin + c] * in[(size_t)c * positions + x];
            ref[(size_t)o * positions + x] = activate(v, Activation::ReLU6);
        }
    EXPECT_LE(relativeError(out, ref), 1e-5);
}

INSTANTIATE_TEST_CASE_P(
    Tstdepth, Kernels_PointwiseConv,
    testing::Values(
        // few positions, many channels: split by output channels (TST's 1/32 rows at 240x320, the
        // tokens), also with a partial last 8-row block
        std::make_tuple(960, 160, 80, false), std::make_tuple(160, 960, 300, true),
        std::make_tuple(203, 300, 100, true),
        // many positions: split by columns; and a product too small for a second thread
        std::make_tuple(64, 64, 4800, true), std::make_tuple(16, 16, 300, false)));


// channels, height, width, kernel, stride, output rows per call, activation
typedef testing::TestWithParam<std::tuple<int, int, int, int, int, int, int>> Kernels_DepthwiseConvRows;

TEST_P(Kernels_DepthwiseConvRows, matches_double_precision_reference)
{
    int channels, h, w, k, s, rowsPerCall, actIndex;
    std::tie(channels, h, w, k, s, rowsPerCall, actIndex) = GetParam();
    const Activation act = (Activation)actIndex;
    namespace kn = cv::tstdepth::kernels;
    RNG rng(channels * 100 + h * 10 + w + k);
    const int oh = kn::convOutputExtent(h, k, s), ow = kn::convOutputExtent(w, k, s);
    const std::vector<float> in = randomVector(rng, (size_t)channels * h * w, -2.f, 2.f);
    const std::vector<float> W = randomVector(rng, (size_t)channels * k * k),
                             bias = randomVector(rng, channels);
    const std::vector<double> ref = convReference(in, W, bias, channels, channels, h, w, k, s, act, true);

    // The output rows in calls of rowsPerCall rows (as the fused IR layer's tiles do), each call
    // writing its rows to its own buffer (dst channel stride = the call's rows x ow).
    std::vector<float> out((size_t)channels * oh * ow);
    for (int y0 = 0; y0 < oh; y0 += rowsPerCall)
    {
        const int y1 = std::min(oh, y0 + rowsPerCall);
        std::vector<float> scratch(kn::depthwiseScratchSize(w, k, s, y0, y1));
        std::vector<float> tile((size_t)channels * (y1 - y0) * ow);
        kn::depthwiseConvRows(in.data(), (size_t)h * w, 0, h, w, W.data(), bias.data(), k, s, channels, y0,
                              y1, tile.data(), (size_t)(y1 - y0) * ow, act, scratch.data());
        for (int c = 0; c < channels; c++)
            std::copy(tile.begin() + (size_t)c * (y1 - y0) * ow,
                      tile.begin() + (size_t)(c + 1) * (y1 - y0) * ow,
                      out.begin() + ((size_t)c * oh + y0) * ow);
    }
    EXPECT_LE(relativeError(out, ref), 1e-5);
}

INSTANTIATE_TEST_CASE_P(
    Tstdepth, Kernels_DepthwiseConvRows,
    testing::Values(
        // TST's kernels and strides; widths around 16 / 32 (the vector blocks), under 16 (scalar),
        // 1-pixel planes; rows per call 7 = a 4-row block + a 2-row block + 1 row
        std::make_tuple(3, 13, 80, 5, 1, 7, 1), std::make_tuple(2, 9, 40, 3, 1, 7, 2),
        std::make_tuple(2, 12, 20, 5, 1, 4, 0), std::make_tuple(3, 15, 33, 3, 2, 7, 2),
        std::make_tuple(2, 30, 64, 5, 2, 3, 1), std::make_tuple(2, 11, 31, 5, 2, 5, 2),
        std::make_tuple(2, 8, 17, 3, 1, 2, 1), std::make_tuple(2, 6, 15, 3, 1, 6, 2),
        std::make_tuple(2, 5, 7, 5, 2, 1, 0), std::make_tuple(1, 1, 1, 3, 1, 1, 2),
        std::make_tuple(1, 1, 1, 5, 2, 1, 2), std::make_tuple(2, 4, 129, 3, 2, 7, 1),
        // output rows 8-15 wide (TST's last encoder rows at 240x320: 10): the 8-float code on AVX-512
        std::make_tuple(3, 15, 20, 5, 2, 4, 2), std::make_tuple(2, 9, 12, 5, 1, 7, 1),
        // a kernel size TST does not use: the generic path
        std::make_tuple(2, 9, 21, 7, 1, 4, 2), std::make_tuple(2, 9, 21, 7, 2, 4, 1)));

// cin, cout, height, width, kernel, stride, activation

typedef testing::TestWithParam<std::tuple<int, int, int, int, int, int, int>> Kernels_ConvKxK;

TEST_P(Kernels_ConvKxK, matches_double_precision_reference)
{
    int cin, cout, h, w, k, s, actIndex;
    std::tie(cin, cout, h, w, k, s, actIndex) = GetParam();
    const Activation act = (Activation)actIndex;
    namespace kn = cv::tstdepth::kernels;
    RNG rng(cin * 100 + cout * 10 + h + w);
    const int oh = kn::convOutputExtent(h, k, s), ow = kn::convOutputExtent(w, k, s);
    const ConvProblem p(rng, cin, cout, h, w, k);
    std::vector<float> out((size_t)cout * oh * ow);
    kn::convKxK(p.planes.data(), cin, h, w, k, s, p.W.data(), p.bias.data(), cout, out.data(), act);

    const std::vector<double> ref = convReference(p.in, p.W, p.bias, cin, cout, h, w, k, s, act, false);
    EXPECT_LE(relativeError(out, ref), 1e-5) << "the kernel this CPU runs";
    // the universal-intrinsics direct kernel as well, which an AVX-512 CPU would otherwise never run
    if (kn::convFewOutputsApplies(k, s, cout) && kn::universalKernelsBuilt())
    {
        std::fill(out.begin(), out.end(), 1e30f);
        kn::convFewOutputsUniversal(p.planes.data(), cin, h, w, k, p.W.data(), p.bias.data(), cout,
                                    out.data(), act);
        EXPECT_LE(relativeError(out, ref), 1e-5)
            << "universal intrinsics (" << kn::universalIntrinsicsIsa() << ")";
    }
}

INSTANTIATE_TEST_CASE_P(
    Tstdepth, Kernels_ConvKxK,
    testing::Values(
        // im2col (cout >= 8): the head's 64 -> 64, the SFF's 128 -> 64 (K = 1152, past the 256
        // chunk), odd sizes, a 5x5, stride 2; the direct kernels (cout < 8): the head's 64 -> 1
        // and the SFF's 32 -> 2 (several bands of rows), a 5x5, a 7x7 (its largest k), 1-pixel and
        // 1-row planes, rows of several 128-position blocks, widths that end in part of a vector
        std::make_tuple(64, 64, 13, 160, 3, 1, 1), std::make_tuple(64, 1, 9, 70, 3, 1, 0),
        std::make_tuple(128, 64, 7, 20, 3, 1, 1), std::make_tuple(5, 9, 11, 17, 5, 1, 2),
        std::make_tuple(16, 8, 9, 33, 3, 1, 2), std::make_tuple(8, 8, 1, 1, 3, 1, 1),
        std::make_tuple(32, 2, 13, 50, 3, 1, 0), std::make_tuple(5, 3, 11, 17, 5, 1, 2),
        std::make_tuple(3, 4, 1, 1, 3, 1, 0), std::make_tuple(2, 3, 1, 40, 3, 1, 1),
        std::make_tuple(3, 16, 15, 21, 3, 2, 1), std::make_tuple(4, 2, 9, 20, 7, 1, 0),
        std::make_tuple(16, 1, 5, 300, 3, 1, 1), std::make_tuple(6, 3, 4, 45, 3, 1, 2),
        std::make_tuple(7, 5, 6, 29, 5, 1, 1), std::make_tuple(4, 7, 3, 11, 3, 1, 0)));

// The plan convKxK follows, by hand: the stem (3 -> 16, 3x3 stride 2, 120x160) unfolds its 60
// output rows in one tile (K = 27: 512 KB holds 4854 columns); a 128-channel 3x3 at width 160
// (K = 1152, 113 columns in 512 KB) takes 2 rows (the >= 256 columns rule); 64 -> 1 takes the direct
// kernel, 64 -> 64 Winograd when given its filters, where a vector build runs them.
TEST(Kernels_ConvPlan, follows_the_documented_rules)
{
    namespace kn = cv::tstdepth::kernels;
    const kn::ConvPlan stem = kn::planConvKxK(3, 120, 160, 3, 2, 16, false);
    EXPECT_EQ(stem.algorithm, kn::ConvAlgorithm::Im2col);
    EXPECT_EQ(stem.rowsPerTile, 60);
    EXPECT_EQ(stem.height, 120);
    EXPECT_EQ(stem.width, 160);
    const kn::ConvPlan wide = kn::planConvKxK(128, 40, 160, 3, 1, 64, false);
    EXPECT_EQ(wide.algorithm, kn::ConvAlgorithm::Im2col) << "no Winograd without the filters";
    EXPECT_EQ(wide.rowsPerTile, 2);
    const bool vectors = kn::useAvx512Kernels() || kn::universalKernelsBuilt();
    EXPECT_EQ(kn::planConvKxK(64, 120, 160, 3, 1, 1, true).algorithm,
              vectors ? kn::ConvAlgorithm::DirectFewOutputs : kn::ConvAlgorithm::Im2col);
    EXPECT_EQ(kn::planConvKxK(64, 120, 160, 3, 1, 64, true).algorithm,
              kn::winogradAvailable() ? kn::ConvAlgorithm::Winograd : kn::ConvAlgorithm::Im2col);
    EXPECT_EQ(kn::planConvKxK(64, 120, 160, 3, 2, 64, true).algorithm, kn::ConvAlgorithm::Im2col)
        << "stride 2 has no Winograd";
}

// A plan made for one input size refuses another (a layer re-plans when cv::dnn brings a new size).
TEST(Kernels_ConvPlan, refuses_an_input_of_another_size)
{
    namespace kn = cv::tstdepth::kernels;
    RNG rng(3);
    const ConvProblem p(rng, 4, 8, 9, 12, 3);
    const kn::ConvPlan plan = kn::planConvKxK(4, 9, 13, 3, 1, 8, false);
    std::vector<float> out((size_t)8 * 9 * 12);
    EXPECT_CV_ERROR(kn::convKxK(plan, p.planes.data(), 4, 9, 12, 3, 1, p.W.data(), p.bias.data(), 8,
                                out.data(), Activation::None),
                    "another input size");
}

// U = G g G^T, checked by hand for the centre tap: g = e_11 gives U = G[:, 1] G[:, 1]^T with
// G[:, 1] = (0, -1/6, 1/6, 1/12, -1/12, 0); and the transform is linear per filter (filter 1 of 2
// is 2x filter 0, in the second of its two input channels).
TEST(Kernels_WinogradFilters, centre_tap_and_layout_match_hand_computed_values)
{
    namespace kn = cv::tstdepth::kernels;
    const int cout = 2, cin = 2;
    std::vector<float> W((size_t)cout * cin * 9, 0.f);
    W[(0 * cin + 0) * 9 + 4] = 1.f;  // out 0, in 0: centre tap 1
    W[(1 * cin + 1) * 9 + 4] = 2.f;  // out 1, in 1: centre tap 2
    const std::vector<float> U = kn::winogradFilters3x3(W.data(), cout, cin);
    ASSERT_EQ(U.size(), (size_t)kn::kWinogradPoints * cout * cin);
    const double g1[6] = {0, -1. / 6, 1. / 6, 1. / 12, -1. / 12, 0};
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++)
        {
            const float* u = &U[(size_t)(i * 6 + j) * cout * cin];  // cout x cin at point (i, j)
            EXPECT_NEAR(u[0 * cin + 0], g1[i] * g1[j], 1e-7) << "point " << i << "," << j;
            EXPECT_NEAR(u[1 * cin + 1], 2 * g1[i] * g1[j], 1e-7) << "point " << i << "," << j;
            EXPECT_EQ(u[0 * cin + 1], 0.f);
            EXPECT_EQ(u[1 * cin + 0], 0.f);
        }
}

// cin, cout, height, width, activation
typedef testing::TestWithParam<std::tuple<int, int, int, int, int>> Kernels_Winograd3x3;

// Winograd trades multiplications for a transform whose rounding error is a few times float32's:
// measured 3e-6 .. 1.1e-5 relative to the output's scale on TST's shapes. The bound is the one
// every optimised kernel keeps (1e-4, the speed work's bar); a wrong transform coefficient, tile offset or
// edge mask gives errors of order 1.
TEST_P(Kernels_Winograd3x3, matches_double_precision_reference)
{
    namespace kn = cv::tstdepth::kernels;
    if (!kn::useAvx512Kernels() && !kn::universalKernelsBuilt())
        GTEST_SKIP() << "Winograd F(4x4, 3x3) needs the AVX-512 kernels or universal intrinsics";
    int cin, cout, h, w, actIndex;
    std::tie(cin, cout, h, w, actIndex) = GetParam();
    const Activation act = (Activation)actIndex;
    RNG rng(cin * 1000 + cout * 10 + h * 7 + w);
    const ConvProblem p(rng, cin, cout, h, w, 3);
    const std::vector<float> U = kn::winogradFilters3x3(p.W.data(), cout, cin);
    const std::vector<double> ref = convReference(p.in, p.W, p.bias, cin, cout, h, w, 3, 1, act, false);
    // the output is pre-filled so that a pixel the kernel never writes shows up
    std::vector<float> out((size_t)cout * h * w, 1e30f);
    kn::convWinograd3x3(p.planes.data(), cin, h, w, U.data(), p.bias.data(), cout, out.data(), act);
    EXPECT_LE(relativeError(out, ref), 1e-4) << "the kernel this CPU runs";
    // the universal-intrinsics kernel as well, which an AVX-512 CPU would otherwise never run
    if (kn::universalKernelsBuilt())
    {
        std::fill(out.begin(), out.end(), 1e30f);
        kn::convWinograd3x3Universal(p.planes.data(), cin, h, w, U.data(), p.bias.data(), cout, out.data(),
                                     act);
        EXPECT_LE(relativeError(out, ref), 1e-4)
            << "universal intrinsics (" << kn::universalIntrinsicsIsa() << ")";
    }
}

INSTANTIATE_TEST_CASE_P(
    Tstdepth, Kernels_Winograd3x3,
    testing::Values(
        // the head's 64 -> 64 and the fusions' 128 -> 64, 64 -> 32 at TST's small maps; sizes that
        // are not multiples of the 4x4 tile (edge masks), blocks of 32 tiles that span tile rows,
        // more than 16 tiles per row (two vector groups), a single pixel, one row, one column,
        // channels that are not multiples of the 8-row GEMM block; maps of <= 96 tiles cut into a
        // block per thread (30x40: 2 x 40 tiles, 15x20: 2 x 10, 7x130: 66 tiles in 33-tile rows),
        // larger ones in blocks of 32 tiles over the threads (60x80)
        std::make_tuple(64, 64, 30, 40, 1), std::make_tuple(128, 64, 15, 20, 1),
        std::make_tuple(72, 40, 7, 130, 2), std::make_tuple(32, 16, 60, 80, 1),
        std::make_tuple(64, 32, 8, 10, 1), std::make_tuple(9, 12, 13, 17, 2),
        std::make_tuple(16, 8, 9, 70, 0), std::make_tuple(8, 8, 1, 1, 1), std::make_tuple(8, 16, 1, 37, 0),
        std::make_tuple(8, 9, 23, 1, 2), std::make_tuple(24, 16, 63, 5, 1)));

// The Winograd block size: 32 tiles on large maps or one thread; small maps split evenly into a
// block per thread (at most 48 tiles each, else two per thread, ...), hand-computed.
TEST(Kernels_WinogradBlocks, small_maps_give_every_thread_a_block_of_its_own)
{
    namespace wg = cv::tstdepth::kernels::winograd;
    EXPECT_EQ(wg::blockTiles(20, 1), 32) << "one thread: large-map blocks";
    EXPECT_EQ(wg::blockTiles(300, 2), 32) << "a 60x80 map: blocks of 32 over the threads";
    EXPECT_EQ(wg::blockTiles(97, 2), 32) << "more than three large blocks";
    EXPECT_EQ(wg::blockTiles(20, 2), 10) << "15x20 on two threads";
    EXPECT_EQ(wg::blockTiles(80, 2), 40) << "30x40 on two threads";
    EXPECT_EQ(wg::blockTiles(96, 2), 48);
    EXPECT_EQ(wg::blockTiles(96, 1), 32);
    EXPECT_EQ(wg::blockTiles(80, 4), 20);
    EXPECT_EQ(wg::blockTiles(7, 2), 4) << "an odd count: the last block is shorter";
    EXPECT_EQ(wg::blockTiles(1, 2), 1);
    for (int threads = 1; threads <= 8; threads++)
        for (int tiles = 1; tiles <= 200; tiles++)
        {
            const int b = wg::blockTiles(tiles, threads);
            ASSERT_TRUE(b >= 1 && b <= wg::kMaxBlockTiles) << tiles << " tiles, " << threads << " threads";
        }
    EXPECT_TRUE(wg::worthThreads(64, 32, 20, 2)) << "the smallest decoder map, 64 -> 32 at 15x20";
    EXPECT_FALSE(wg::worthThreads(64, 32, 20, 1));
    EXPECT_FALSE(wg::worthThreads(8, 8, 16, 2)) << "a tiny convolution stays on one thread";
}

// convKxK takes the Winograd path where it pays when given the transformed filters, and the
// result stays that of the convolution (on any CPU: elsewhere it ignores them).
TEST(Kernels_ConvKxK, with_winograd_filters_matches_double_precision_reference)
{
    namespace kn = cv::tstdepth::kernels;
    const int cin = 32, cout = 16, h = 36, w = 44;
    ASSERT_EQ(kn::winogradPays(cin, cout, h, w), kn::winogradAvailable()) << "the case must reach Winograd";
    RNG rng(7);
    const ConvProblem p(rng, cin, cout, h, w, 3);
    const std::vector<float> U = kn::winogradFilters3x3(p.W.data(), cout, cin);
    std::vector<float> out((size_t)cout * h * w, 1e30f);
    kn::convKxK(p.planes.data(), cin, h, w, 3, 1, p.W.data(), p.bias.data(), cout, out.data(),
                Activation::ReLU, U.data());
    const std::vector<double> ref =
        convReference(p.in, p.W, p.bias, cin, cout, h, w, 3, 1, Activation::ReLU, false);
    EXPECT_LE(relativeError(out, ref), 1e-4);
}

// Softmax down the columns against the definition in double precision, on scores as large as
// an attention's (|x| up to 80: exp without the max subtracted would overflow float), on widths
// with and without a vector tail.
TEST(Kernels_SoftmaxColumns, matches_double_precision_reference)
{
    RNG rng(7);
    for (int cols : {1, 7, 16, 300})
        for (int rows : {1, 5, 300})
        {
            std::vector<float> m = randomVector(rng, (size_t)rows * cols, -80.f, 80.f),
                               work(2 * (size_t)cols);
            const std::vector<float> x = m;
            cv::tstdepth::kernels::softmaxColumns(m.data(), rows, cols, work.data());
            double worstAbs = 0, worstRel = 0;  // relative where the probability is not tiny
            for (int i = 0; i < cols; i++)
            {
                double mx = -1e300, sum = 0;
                for (int j = 0; j < rows; j++)
                    mx = std::max(mx, (double)x[(size_t)j * cols + i]);
                for (int j = 0; j < rows; j++)
                    sum += std::exp((double)x[(size_t)j * cols + i] - mx);
                for (int j = 0; j < rows; j++)
                {
                    const double ref = std::exp((double)x[(size_t)j * cols + i] - mx) / sum;
                    const double err = std::abs(m[(size_t)j * cols + i] - ref);
                    worstAbs = std::max(worstAbs, err);
                    if (ref > 1e-3)
                        worstRel = std::max(worstRel, err / ref);
                }
            }
            EXPECT_LT(worstAbs, 1e-6) << rows << " x " << cols;
            EXPECT_LT(worstRel, 1e-5) << rows << " x " << cols;
        }
}

// The per-thread scratch is what keeps the fused layers from mapping (and page-faulting) fresh
// buffers in every forward: a slot hands back the same memory while it is big enough, grows when
// asked for more, and two slots never overlap (one call chain holds several at once).
TEST(Runtime_ThreadScratch, reuses_a_slot_and_keeps_slots_apart)
{
    namespace rt = cv::tstdepth::runtime;
    float* a = rt::threadScratch(rt::ScratchSlot::ConvTile, 1000);
    float* b = rt::threadScratch(rt::ScratchSlot::WinogradTiles, 1000);
    EXPECT_EQ(rt::threadScratch(rt::ScratchSlot::ConvTile, 500), a);
    EXPECT_EQ(rt::threadScratch(rt::ScratchSlot::ConvTile, 1000), a);
    EXPECT_TRUE(b + 1000 <= a || a + 1000 <= b) << "slots overlap";
    float* grown = rt::threadScratch(rt::ScratchSlot::ConvTile, 1 << 20);
    grown[(1 << 20) - 1] = 1.f;  // the whole size is usable (ASan checks the bound in CI)
    EXPECT_EQ(rt::threadScratch(rt::ScratchSlot::ConvTile, 1 << 19), grown);
    float* other = nullptr;
    std::thread([&] { other = rt::threadScratch(rt::ScratchSlot::ConvTile, 1000); }).join();
    EXPECT_NE(other, grown) << "threads must not share a slot";
}

}}  // namespace
