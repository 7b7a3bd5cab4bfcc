// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Tiny ONNX files with the tstdepth custom ops (test/data/layers, made by
// tools/make_layer_fixtures.py with a float64 reference of the contract) imported by OpenCV's ONNX
// importer: checks the node -> layer dispatch, the blob order, attributes and the maths together.
#include "test_precomp.hpp"

namespace opencv_test { namespace {

struct OnnxCase
{
    const char* name;
    std::vector<std::string> inputs;
};

static void PrintTo(const OnnxCase& c, std::ostream* os)
{
    *os << c.name;
}

typedef testing::TestWithParam<OnnxCase> CustomOpOnnx;

TEST_P(CustomOpOnnx, matches_stored_reference_output)
{
    const OnnxCase& c = GetParam();
    const std::string base = std::string("layers/") + c.name;
    dnn::Net net = dnn::readNetFromONNX(cvtest::findDataFile(base + ".onnx"));
    ASSERT_FALSE(net.empty());
    for (size_t i = 0; i < c.inputs.size(); i++)
        net.setInput(tstdepth::loadNpyBlob(cvtest::findDataFile(base + format(".input%d.npy", (int)i))),
                     c.inputs[i]);
    const Mat out = net.forward().clone();
    const Mat expected = tstdepth::loadNpyBlob(cvtest::findDataFile(base + ".output.npy"));
    ASSERT_EQ(dnn::shape(out), dnn::shape(expected));
    EXPECT_LE(cv::norm(out, expected, NORM_INF), 2e-5) << c.name;
    EXPECT_GT(cv::norm(expected, NORM_INF), 0.1) << "a fixture of zeros would prove nothing";
}

INSTANTIATE_TEST_CASE_P(
    Tstdepth, CustomOpOnnx,
    testing::Values(OnnxCase{"attention", {"t", "g"}}, OnnxCase{"attention_b2", {"t", "g"}},
                    OnnxCase{"attention_tst", {"t", "g"}}, OnnxCase{"attention_self", {"t"}},
                    OnnxCase{"attention_folded", {"t", "g"}}, OnnxCase{"ffn", {"t"}},
                    OnnxCase{"ffn_b2", {"t"}}, OnnxCase{"ffn_act", {"t"}}, OnnxCase{"ffn_folded", {"t"}},
                    OnnxCase{"pool", {"x", "ref"}}, OnnxCase{"pool_overlap_b2", {"x", "ref"}},
                    OnnxCase{"pool_up", {"x", "ref"}}, OnnxCase{"resize", {"x", "ref"}},
                    OnnxCase{"resize_b2", {"x", "ref"}}, OnnxCase{"resize_down", {"x", "ref"}},
                    OnnxCase{"mixed", {"image", "gref"}}));

}}  // namespace
