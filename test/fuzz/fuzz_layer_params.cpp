// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// libFuzzer target: the custom layers' attribute and weight parsing, all eight of them (the four
// token / resampling layers, the three fused ones and Conv). The bytes choose a layer type, its attributes (present or not, any int / float / string value), its weight blobs (count,
// dims, extents 0-9, element type, values including NaN/Inf) and the input shapes; then
// create() -> getMemoryShapes() -> (if that accepts the shapes) forward() on tensors of those
// shapes. Each step must succeed or throw cv::Exception. Extents are kept small so one input
// runs in microseconds; the point is the checks, not the arithmetic.
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/tstdepth.hpp>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

class Bytes
{
public:
    Bytes(const uint8_t* d, size_t n) : d_(d), n_(n) {}
    uint8_t u8() { return i_ < n_ ? d_[i_++] : 0; }
    int range(int lo, int hi) { return lo + (int)(u8() % (unsigned)(hi - lo + 1)); }  // inclusive
    int32_t i32()
    {
        uint32_t v = 0;
        for (int k = 0; k < 4; k++)
            v = (v << 8) | u8();
        return (int32_t)v;
    }
    float f32()
    {
        const uint32_t v = (uint32_t)i32();
        float f;
        std::memcpy(&f, &v, 4);
        return f;
    }
    // Mostly plausible values, sometimes anything: the interesting cases are near the limits.
    int intAttr()
    {
        switch (u8() % 4)
        {
        case 0: return i32();
        case 1: return range(-2, 2);
        default: return range(1, 16);
        }
    }
    float floatValue()
    {
        switch (u8() % 6)
        {
        case 0: return f32();
        case 1: return 0.f;
        default: return (float)range(-40, 40) / 8.f;
        }
    }
    bool done() const { return i_ >= n_; }

private:
    const uint8_t* d_;
    size_t n_, i_ = 0;
};

// Indices are part of the corpus format (test/fuzz/make_seeds.py): append, never reorder.
const char* const kTypes[] = {"tstdepth.SharedTokenAttention",
                              "tstdepth.TokenFFN",
                              "tstdepth.AdaptiveAvgPoolLike",
                              "tstdepth.ResizeBilinearLike",
                              "tstdepth.InvertedResidual",
                              "tstdepth.SelectiveFeatureFusion",
                              "tstdepth.DepthHead",
                              "tstdepth.Conv"};
const int kNumTypes = (int)(sizeof(kTypes) / sizeof(kTypes[0]));
// Attribute mask bits 0-3: these int keys; bits 4-5: "scale", "eps"; bit 6: "stride" and
// "residual" (the fused InvertedResidual's, Conv's stride); bit 7: "max_depth" (DepthHead's).
// Conv alone reads one more byte here: its "activation" (one of kActivations).
const char* const kIntKeys[] = {"num_heads", "key_dim", "value_dim", "act_after_fc1"};
const char* const kFloatKeys[] = {"scale", "eps"};
const char* const kActivations[] = {"none", "relu", "relu6", "gelu"};

cv::Mat blobFrom(Bytes& in)
{
    const int dims = in.range(1, 4);
    std::vector<int> shape(dims);
    for (int& s : shape)
        s = in.range(0, 9);
    static const int kTypesOfBlobs[] = {CV_32F, CV_32F, CV_32F, CV_32F, CV_32F, CV_64F, CV_8U, CV_32S};
    const int type = kTypesOfBlobs[in.u8() % 8];
    cv::Mat m(dims, shape.data(), type);
    if (type == CV_32F)
        for (size_t i = 0; i < m.total(); i++)
            m.ptr<float>()[i] = in.floatValue();
    else if (m.total())
        m.setTo(cv::Scalar::all(in.range(0, 3)));
    return m;
}

// TSTDEPTH_FUZZ_TRACE=1 prints how far each input got (and why it stopped): how the seeds of
// test/fuzz/make_seeds.py are checked to reach forward().
bool g_trace = false;
void trace(const cv::dnn::LayerParams& lp, const char* stage, const char* why = "")
{
    if (g_trace)
        std::fprintf(stderr, "fuzz_layer_params: %s reached %s %s\n", lp.type.c_str(), stage, why);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    cv::tstdepth::registerLayers();
    cv::setNumThreads(1);
    g_trace = std::getenv("TSTDEPTH_FUZZ_TRACE") != nullptr;
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    Bytes in(data, size);
    cv::dnn::LayerParams lp;
    lp.name = "fuzzed";
    lp.type = kTypes[in.u8() % kNumTypes];
    const int attrMask = in.u8();
    auto setInt = [&](const char* key) {
        if (in.u8() % 16 == 0)
            lp.set(key, cv::String("not a number"));
        else
            lp.set(key, in.intAttr());
    };
    for (int k = 0; k < 4; k++)
        if (attrMask & (1 << k))
            setInt(kIntKeys[k]);
    for (int k = 0; k < 2; k++)
        if (attrMask & (1 << (4 + k)))
            lp.set(kFloatKeys[k], in.floatValue());
    if (attrMask & (1 << 6))
    {
        setInt("stride");
        setInt("residual");
    }
    if (attrMask & (1 << 7))
        lp.set("max_depth", in.floatValue());
    if (lp.type == "tstdepth.Conv")
        lp.set("activation", cv::String(kActivations[in.u8() % 4]));
    const int nBlobs = in.range(0, 24);
    for (int b = 0; b < nBlobs; b++)
        lp.blobs.push_back(blobFrom(in));

    const int nInputs = in.range(0, 3);
    std::vector<cv::dnn::MatShape> inShapes(nInputs);
    for (cv::dnn::MatShape& s : inShapes)
    {
        s.resize(in.range(3, 5));
        for (int& d : s)
            d = in.range(0, 1) ? in.range(1, 5) : in.range(-1, 40);
    }

    cv::Ptr<cv::dnn::Layer> layer;
    try
    {
        layer = cv::dnn::LayerFactory::createLayerInstance(lp.type, lp);
        if (!layer)
            __builtin_trap();  // registered types must construct or throw
    }
    catch (const cv::Exception& e)
    {
        trace(lp, "create", e.what());
        return 0;
    }

    std::vector<cv::dnn::MatShape> outShapes, internalShapes;
    try
    {
        layer->getMemoryShapes(inShapes, 1, outShapes, internalShapes);
        layer->getFLOPS(inShapes, outShapes);
    }
    catch (const cv::Exception& e)
    {
        trace(lp, "getMemoryShapes", e.what());
        return 0;
    }

    // Run forward only on shapes cv::dnn could allocate at run time (no 0 / negative extents) and
    // small enough to stay fast.
    auto runnable = [](const std::vector<cv::dnn::MatShape>& shapes) {
        for (const cv::dnn::MatShape& s : shapes)
        {
            double total = 1;
            for (int d : s)
            {
                if (d <= 0)
                    return false;
                total *= d;
            }
            if (total > 1e6)
                return false;
        }
        return true;
    };
    if (!runnable(inShapes) || !runnable(outShapes) || !runnable(internalShapes))
    {
        trace(lp, "getMemoryShapes", "(shapes not runnable)");
        return 0;
    }
    std::vector<cv::Mat> inputs, outputs, internals;
    for (const cv::dnn::MatShape& s : inShapes)
    {
        inputs.emplace_back((int)s.size(), s.data(), CV_32F);
        for (size_t i = 0; i < inputs.back().total(); i++)
            inputs.back().ptr<float>()[i] = in.floatValue();
    }
    for (const cv::dnn::MatShape& s : outShapes)
        outputs.emplace_back((int)s.size(), s.data(), CV_32F);
    for (const cv::dnn::MatShape& s : internalShapes)
        internals.emplace_back((int)s.size(), s.data(), CV_32F);
    try
    {
        layer->finalize(inputs, outputs);
        layer->forward(inputs, outputs, internals);
        trace(lp, "the end of forward");
    }
    catch (const cv::Exception& e)
    {
        trace(lp, "forward", e.what());
    }
    return 0;
}
