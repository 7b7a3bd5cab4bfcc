// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Whole TST / TST-S models exported by tools/export_onnx.py (random weights, randomised BatchNorm
// statistics) run in cv::dnn with the module's layers, against PyTorch, at the paper's four sizes;
// and their size counted as the paper counts it. The fixtures are made by
// tools/make_roundtrip_fixtures.py (ctest runs it first, into <build>/tstdepth_fixtures; or set
// TSTDEPTH_ROUNDTRIP_DIR).
#include "test_precomp.hpp"

#include <opencv2/core/utils/filesystem.hpp>
#include <fstream>
#include <map>

namespace opencv_test { namespace {

struct RoundtripCase
{
    std::string variant, size, onnx, input, output;
};

static std::string fixtureDir()
{
    const char* env = std::getenv("TSTDEPTH_ROUNDTRIP_DIR");
#ifdef TSTDEPTH_ROUNDTRIP_DIR
    const std::string dir = env ? env : TSTDEPTH_ROUNDTRIP_DIR;
#else
    const std::string dir = env ? env : "";
#endif
    if (dir.empty() || !utils::fs::exists(dir + "/manifest.txt"))
        CV_Error(Error::StsObjectNotFound, "round-trip fixtures not found in '" + dir +
                                               "': run "
                                               "`/usr/bin/python3 tools/make_roundtrip_fixtures.py --out " +
                                               dir + "` (ctest does)");
    return dir;
}

static std::vector<RoundtripCase> readManifest(const std::string& name = "manifest.txt")
{
    std::ifstream f(fixtureDir() + "/" + name);
    std::vector<RoundtripCase> cases;
    RoundtripCase c;
    while (f >> c.variant >> c.size >> c.onnx >> c.input >> c.output)
        cases.push_back(c);
    return cases;
}

static double maxAbsDiff(const Mat& a, const Mat& b)
{
    Mat diff;
    absdiff(a.reshape(1, 1), b.reshape(1, 1), diff);
    double m;
    minMaxLoc(diff, nullptr, &m);
    return m;
}

/** Runs each case's model on its input and compares with PyTorch computed in float64.
 *  The bound: 1e-4 m (1e-5 of the 10 m range), or 2x PyTorch's own float32 error where that is
 *  larger (the float32 PyTorch model is up to ~3e-4 m from float64 on these random-weight nets: no
 *  float32 engine can promise much less). The mean error is bounded at 2e-5 m in every case. */
static void checkCases(const std::vector<RoundtripCase>& cases)
{
    std::map<std::string, dnn::Net> nets;  // one import per file, not per size
    for (const RoundtripCase& c : cases)
    {
        if (!nets.count(c.onnx))
            nets[c.onnx] = dnn::readNetFromONNX(fixtureDir() + "/" + c.onnx);
        dnn::Net& net = nets[c.onnx];
        const Mat input = tstdepth::loadNpyBlob(fixtureDir() + "/" + c.input);
        const Mat expected = tstdepth::loadNpyBlob(fixtureDir() + "/" + c.output);
        std::string f32 = c.output;
        f32.replace(f32.rfind(".npy"), 4, "_f32.npy");
        const Mat torch32 = tstdepth::loadNpyBlob(fixtureDir() + "/" + f32);
        net.setInput(input);
        const Mat out = net.forward().clone();
        ASSERT_EQ(dnn::shape(out), dnn::shape(expected)) << c.variant << " " << c.size;

        const double maxErr = maxAbsDiff(out, expected), torchErr = maxAbsDiff(torch32, expected);
        Mat diff;
        absdiff(out.reshape(1, 1), expected.reshape(1, 1), diff);
        const double meanErr = mean(diff)[0];
        Scalar m, sd;
        meanStdDev(expected.reshape(1, 1), m, sd);
        EXPECT_GT(sd[0], 0.5) << "the reference depth must spread over the range to be a real check";
        // 2x: the fused layers (tstdepth.InvertedResidual / SelectiveFeatureFusion / DepthHead)
        // sum in another float32 order than cv::dnn's convolutions; measured 0.5 - 1.8x torch32.
        EXPECT_LE(maxErr, std::max(1e-4, 2.0 * torchErr)) << c.variant << " " << c.size;
        EXPECT_LE(meanErr, 2e-5) << c.variant << " " << c.size;
        std::cout << cv::format("[ ROUNDTRIP ] %-10s %-8s max |cv - torch64| = %.2e m (torch32: %.2e m), "
                                "mean %.2e m\n",
                                c.variant.c_str(), c.size.c_str(), maxErr, torchErr, meanErr);
    }
}

TEST(TstRoundtrip, cvdnn_matches_pytorch_at_the_paper_sizes)
{
    const std::vector<RoundtripCase> cases = readManifest();
    ASSERT_EQ(cases.size(), 8u) << "TST and TST-S at 4 sizes";
    checkCases(cases);
}

TEST(TstRoundtrip, ablations_match_pytorch)
{
    // "TST w/ self-attn." (the attention op with g = t) and "TST w/o Trans." (no connection module).
    const std::vector<RoundtripCase> cases = readManifest("manifest_ablation.txt");
    ASSERT_EQ(cases.size(), 6u);
    checkCases(cases);
}

TEST(TstRoundtrip, calibrated_model_matches_pytorch_at_each_width)
{
    // The pixel-scale calibration in the depth head: one file, a scale read off each input width
    // (1.15 x (W / 320) ^ 0.3: 1.15, 1.42, 1.73 at the three widths).
    const std::vector<RoundtripCase> cases = readManifest("manifest_calibrated.txt");
    ASSERT_EQ(cases.size(), 3u);
    checkCases(cases);
}

TEST(TstRoundtrip, plain_ops_export_matches_pytorch)
{
    // The dnn form without the fused InvertedResidual / SFF / DepthHead ops (--no-fused-ops):
    // cv::dnn's own Conv/BatchNorm/... layers for those parts.
    const std::vector<RoundtripCase> cases = readManifest("manifest_plain.txt");
    ASSERT_EQ(cases.size(), 4u);
    checkCases(cases);
}

// TST_SPEC §5 / the paper's Table I: params and thop-convention GMACs (±1 %).
TEST(TstRoundtrip, counts_match_the_paper)
{
    struct Expected
    {
        const char* variant;
        int64 params;
        double gmacs[4];
    };
    const Expected table[] = {{"TST", 1795847, {0.67, 2.65, 1.06, 4.25}},
                              {"TST-S", 1272695, {0.56, 2.21, 0.89, 3.54}}};
    const Size sizes[] = {Size(320, 240), Size(640, 480), Size(640, 192), Size(1280, 384)};
    const std::vector<RoundtripCase> cases = readManifest();
    for (const Expected& e : table)
    {
        std::string onnx;
        for (const RoundtripCase& c : cases)
            if (c.variant == e.variant)
                onnx = c.onnx;
        ASSERT_FALSE(onnx.empty()) << e.variant;
        std::string plain = onnx;
        plain.replace(plain.find("_dnn.onnx"), 9, "_plain_dnn.onnx");
        const dnn::Net net = dnn::readNetFromONNX(fixtureDir() + "/" + onnx);  // unfused
        const dnn::Net plainNet = dnn::readNetFromONNX(fixtureDir() + "/" + plain);
        for (int i = 0; i < 4; i++)
        {
            const tstdepth::ModelComplexity c = tstdepth::computeComplexity(net, sizes[i]);
            EXPECT_EQ(c.params, e.params) << e.variant;
            EXPECT_NEAR(c.macs / 1e9, e.gmacs[i], 0.01 * e.gmacs[i]) << e.variant << " " << sizes[i];
            EXPECT_TRUE(c.uncountedLayerTypes.empty());
            EXPECT_GT(c.attentionMacs, 0);
            EXPECT_NEAR(c.outputResizeMacs, 11.0 * sizes[i].area(), 1);
            // the fused ops report exactly what the plain layers they replace count
            const tstdepth::ModelComplexity p = tstdepth::computeComplexity(plainNet, sizes[i]);
            EXPECT_EQ(p.params, c.params) << e.variant;
            EXPECT_NEAR(p.macs, c.macs, 1e-9 * c.macs) << e.variant << " " << sizes[i];
        }
    }
}

TEST(TstRoundtrip, estimator_reads_the_exported_model)
{
    const std::vector<RoundtripCase> cases = readManifest();
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(fixtureDir() + "/" + cases[0].onnx);
    EXPECT_EQ(est->getMetadata("tstdepth.variant"), cases[0].variant);
    EXPECT_DOUBLE_EQ(est->getModelMaxDepth(), 10.0);
    EXPECT_EQ(est->getParams().inputSize, Size(640, 480));
    EXPECT_NEAR(est->getParams().mean[0], 0.485, 1e-9);
    EXPECT_NEAR(est->getParams().std[2], 0.225, 1e-9);
    Mat image(333, 517, CV_8UC3), depth;
    randu(image, 0, 255);
    est->estimate(image, depth);
    ASSERT_EQ(depth.size(), image.size());
    double lo, hi;
    minMaxLoc(depth, &lo, &hi);
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 10.0);  // sigmoid * max_depth
}

}}  // namespace
