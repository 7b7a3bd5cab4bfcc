// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "precomp.hpp"
#include "kernels/cpu_dispatch.hpp"
#include "kernels/int8.hpp"
#include "layers/precision_switch.hpp"

namespace cv { namespace tstdepth {

bool isPrecisionSupported(int precision)
{
    switch (precision)
    {
    case PRECISION_FP32: return true;
    case PRECISION_BF16: return kernels::useBf16Kernels();
    case PRECISION_INT8: return kernels::useVnniKernels();
    default: return false;
    }
}

void checkPrecision(int precision, const char* what)
{
    if (precision != PRECISION_FP32 && precision != PRECISION_BF16 && precision != PRECISION_INT8)
        CV_Error(Error::StsOutOfRange, format("%s: unknown precision %d (use PRECISION_FP32 = 0, "
                                              "PRECISION_BF16 = 1 or PRECISION_INT8 = 2)",
                                              what, precision));
    if (!isPrecisionSupported(precision))
        CV_Error(Error::StsNotImplemented,
                 format("%s: %s needs a CPU with %s "
                        "(and a build with the AVX-512 kernels, TSTDEPTH_DISABLE_AVX512 unset), which this "
                        "one lacks; check isPrecisionSupported() first, or use PRECISION_FP32",
                        what, precision == PRECISION_BF16 ? "PRECISION_BF16" : "PRECISION_INT8",
                        precision == PRECISION_BF16 ? "AVX512-BF16" : "AVX512-VNNI"));
}

void setPrecision(dnn::Net& net, int precision)
{
    checkPrecision(precision, "tstdepth::setPrecision");
    if (net.empty())
        CV_Error(Error::StsBadArg, "tstdepth::setPrecision: the network is empty (load a model first)");
    for (const String& name : net.getLayerNames())
    {
        Ptr<dnn::Layer> layer = net.getLayer(net.getLayerId(name));
        if (PrecisionSwitch* s = dynamic_cast<PrecisionSwitch*>(layer.get()))
            s->setPrecision(precision);
    }
}

}}  // namespace cv::tstdepth
