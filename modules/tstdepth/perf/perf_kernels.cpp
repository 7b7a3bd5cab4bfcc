// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The compute kernels under the fused layers, alone, at TST's shapes for a 480x640 input (their
// accuracy tests: test/test_kernels.cpp). TSTDEPTH_DISABLE_AVX512=1 times the AVX2 / Eigen path.
#include "perf_precomp.hpp"

#include "../src/kernels/bf16.hpp"
#include "../src/kernels/conv_gemm.hpp"
#include "../src/kernels/depthwise_conv.hpp"
#include "../src/kernels/pointwise_conv.hpp"
#include "../src/kernels/softmax.hpp"
#include "../src/kernels/winograd_conv.hpp"
#include "../src/kernels/cpu_dispatch.hpp"
#include "../src/kernels/int8.hpp"

#include <vector>

namespace opencv_test { namespace {
namespace kn = cv::tstdepth::kernels;

static std::vector<float> randomFloats(size_t n)
{
    std::vector<float> v(n);
    Mat m(1, (int)n, CV_32F, v.data());
    randu(m, -1, 1);
    return v;
}

// cout, cin, positions: layers.1's expand (16 -> 64 on 2 rows of 320), layers.2's project
// (96 -> 32 on 6 rows of 160), layers.8's expand (160 -> 960 on 15x20), the head's im2col'd 3x3
// (576 -> 64 on 2 rows of 160)
struct GemmShape
{
    int cout, cin, positions;
};
static const GemmShape kGemms[] = {{64, 16, 640}, {32, 96, 960}, {960, 160, 300}, {64, 576, 320}};

struct TstKernel_Gemm : perf::TestBaseWithParam<int>
{
    // pointwiseConvBlock on kGemms[GetParam()], float32 or (bf16) on the BF16 GEMM
    void timeGemm(bool bf16)
    {
        const GemmShape g = kGemms[GetParam()];
        const std::vector<float> W = randomFloats((size_t)g.cout * g.cin),
                                 in = randomFloats((size_t)g.cin * g.positions);
        const std::vector<uint32_t> Wp =
            bf16 ? kn::packBf16Pairs(W.data(), g.cout, g.cin) : std::vector<uint32_t>();
        const kn::GemmWeights weights(W.data(), bf16 ? Wp.data() : nullptr);
        const std::vector<float> bias = randomFloats(g.cout);
        std::vector<float> out((size_t)g.cout * g.positions);
        TEST_CYCLE()
        kn::pointwiseConvBlock(weights, bias.data(), in.data(), g.positions, nullptr, 0, out.data(),
                               g.positions, g.cout, g.cin, g.positions, kn::Activation::ReLU);
    }
};

PERF_TEST_P(TstKernel_Gemm, pointwiseConvBlock, testing::Values(0, 1, 2, 3))
{
    timeGemm(false);
    SANITY_CHECK_NOTHING();
}

// The same shapes at PRECISION_BF16 (gemm_bf16_avx512.cpp; accuracy: test/test_precision.cpp).
PERF_TEST_P(TstKernel_Gemm, pointwiseConvBlock_bf16, testing::Values(0, 1, 2, 3))
{
    if (!kn::useBf16Kernels())
        GTEST_SKIP() << "no AVX512-BF16 here";
    timeGemm(true);
    SANITY_CHECK_NOTHING();
}

// The same shapes on the int8 GEMM (AVX512-VNNI; accuracy: test/test_int8.cpp): the product
// alone on an operand already quantised and packed, and with the packing (what a layer whose
// input comes in float32 pays).
struct TstKernel_GemmInt8 : perf::TestBaseWithParam<int>
{
    void timeInt8(bool withPacking)
    {
        if (!kn::useVnniKernels())
            GTEST_SKIP() << "no AVX512-VNNI kernels here";
        const GemmShape g = kGemms[GetParam()];
        const std::vector<float> W = randomFloats((size_t)g.cout * g.cin),
                                 in = randomFloats((size_t)g.cin * g.positions), bias = randomFloats(g.cout);
        const kn::Int8Weights q = kn::quantizeWeightsInt8(W.data(), g.cout, g.cin);
        std::vector<uint8_t> packed((size_t)q.K4 * g.positions);
        const float xScale = 1.f / 127;
        kn::packActivationsU8(in.data(), g.positions, g.cin, g.positions, xScale, packed.data());
        std::vector<float> out((size_t)g.cout * g.positions);
        TEST_CYCLE()
        {
            if (withPacking)
                kn::packActivationsU8(in.data(), g.positions, g.cin, g.positions, xScale, packed.data());
            kn::gemmInt8Vnni(q, 0, g.cout, packed.data(), g.positions, xScale, bias.data(), nullptr, 0,
                             out.data(), g.positions, kn::Activation::ReLU);
        }
    }
};

PERF_TEST_P(TstKernel_GemmInt8, gemmInt8Vnni, testing::Values(0, 1, 2, 3))
{
    timeInt8(false);
    SANITY_CHECK_NOTHING();
}

PERF_TEST_P(TstKernel_GemmInt8, gemmInt8Vnni_with_packing, testing::Values(0, 1, 2, 3))
{
    timeInt8(true);
    SANITY_CHECK_NOTHING();
}

// channels, height, width, kernel, stride: layers.1 (3x3 s2 at 240x320), layers.4 (5x5 s1 at
// 60x80), layers.7 (5x5 s2 at 30x40), layers.8 (5x5 s1 at 15x20); whole planes in one call
struct DepthwiseShape
{
    int channels, h, w, k, s;
};
static const DepthwiseShape kDepthwise[] = {{64, 240, 320, 3, 2},
                                            {192, 60, 80, 5, 1},
                                            {768, 30, 40, 5, 2},
                                            {960, 15, 20, 5, 1}};

typedef perf::TestBaseWithParam<int> TstKernel_Depthwise;

PERF_TEST_P(TstKernel_Depthwise, depthwiseConvRows, testing::Values(0, 1, 2, 3))
{
    const DepthwiseShape d = kDepthwise[GetParam()];
    const int oh = kn::convOutputExtent(d.h, d.k, d.s), ow = kn::convOutputExtent(d.w, d.k, d.s);
    const std::vector<float> in = randomFloats((size_t)d.channels * d.h * d.w);
    const std::vector<float> W = randomFloats((size_t)d.channels * d.k * d.k),
                             bias = randomFloats(d.channels);
    std::vector<float> out((size_t)d.channels * oh * ow),
        scratch(kn::depthwiseScratchSize(d.w, d.k, d.s, 0, oh));
    TEST_CYCLE()
    kn::depthwiseConvRows(in.data(), (size_t)d.h * d.w, 0, d.h, d.w, W.data(), bias.data(), d.k, d.s,
                          d.channels, 0, oh, out.data(), (size_t)oh * ow, kn::Activation::ReLU,
                          scratch.data());
    SANITY_CHECK_NOTHING();
}

// cin, cout, height, width: the head's 64 -> 64 and 64 -> 1 (the direct kernel on AVX-512) at
// 120x160, fusion3's 128 -> 64 and 64 -> 32 at 60x80
struct ConvShape
{
    int cin, cout, h, w;
};
static const ConvShape kConvs[] = {{64, 64, 120, 160},
                                   {64, 1, 120, 160},
                                   {128, 64, 60, 80},
                                   {64, 32, 60, 80}};

typedef perf::TestBaseWithParam<int> TstKernel_Conv3x3;

// convKxK without the Winograd filters: im2col (cout >= 8) or the direct kernel (cout < 8)
PERF_TEST_P(TstKernel_Conv3x3, convKxK, testing::Values(0, 1, 2, 3))
{
    const ConvShape c = kConvs[GetParam()];
    const std::vector<float> in = randomFloats((size_t)c.cin * c.h * c.w);
    const std::vector<float> W = randomFloats((size_t)c.cout * c.cin * 9), bias = randomFloats(c.cout);
    std::vector<const float*> planes;
    for (int i = 0; i < c.cin; i++)
        planes.push_back(in.data() + (size_t)i * c.h * c.w);
    std::vector<float> out((size_t)c.cout * c.h * c.w);
    TEST_CYCLE()
    kn::convKxK(planes.data(), c.cin, c.h, c.w, 3, 1, W.data(), bias.data(), c.cout, out.data(),
                kn::Activation::ReLU);
    SANITY_CHECK_NOTHING();
}

// The operands of one Winograd kernel call (convWinograd3x3's signature) on shape c.
struct WinogradProblem
{
    explicit WinogradProblem(const ConvShape& shape)
        : c(shape), in(randomFloats((size_t)c.cin * c.h * c.w)), W(randomFloats((size_t)c.cout * c.cin * 9)),
          bias(randomFloats(c.cout)), U(kn::winogradFilters3x3(W.data(), c.cout, c.cin)),
          out((size_t)c.cout * c.h * c.w)
    {
        for (int i = 0; i < c.cin; i++)
            planes.push_back(in.data() + (size_t)i * c.h * c.w);
    }
    template <class WinogradFn>
    void run(WinogradFn winograd)
    {
        winograd(planes.data(), c.cin, c.h, c.w, U.data(), bias.data(), c.cout, out.data(),
                 kn::Activation::ReLU);
    }
    ConvShape c;
    std::vector<float> in, W, bias, U, out;
    std::vector<const float*> planes;
};

// The same 3x3s by Winograd F(4x4, 3x3) (the path the layers take for cout >= 8; AVX-512, or
// universal intrinsics with TSTDEPTH_DISABLE_AVX512=1)
PERF_TEST_P(TstKernel_Conv3x3, convWinograd3x3, testing::Values(0, 2, 3))
{
    if (!kn::winogradAvailable())
        GTEST_SKIP() << "Winograd F(4x4, 3x3) needs the AVX-512 kernels or universal intrinsics";
    WinogradProblem p(kConvs[GetParam()]);
    TEST_CYCLE() p.run(kn::convWinograd3x3);
    SANITY_CHECK_NOTHING();
}

// The universal-intrinsics Winograd (the build the CPU runs: AVX-512 width here, where the layers
// take the hand-written AVX-512 kernel above), against the AVX-512 one
PERF_TEST_P(TstKernel_Conv3x3, convWinograd3x3Universal, testing::Values(0, 2, 3))
{
    if (!kn::universalKernelsBuilt())
        GTEST_SKIP() << "this build has no universal intrinsics";
    WinogradProblem p(kConvs[GetParam()]);
    TEST_CYCLE() p.run(kn::convWinograd3x3Universal);
    SANITY_CHECK_NOTHING();
}

// The attention's softmax, one head's scores at 480x640 (global 15x20 tokens x local 15x20
// positions)
PERF_TEST(TstKernel_Softmax, softmaxColumns_300x300)
{
    const int rows = 300, cols = 300;
    const std::vector<float> scores = randomFloats((size_t)rows * cols);
    std::vector<float> m = scores, work(2 * (size_t)cols);
    TEST_CYCLE()
    {
        std::copy(scores.begin(), scores.end(), m.begin());
        kn::softmaxColumns(m.data(), rows, cols, work.data());
    }
    SANITY_CHECK_NOTHING();
}

}}  // namespace
