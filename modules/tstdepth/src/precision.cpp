// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "precomp.hpp"
#include "kernels/cpu_dispatch.hpp"
#include "layers/precision_switch.hpp"

namespace cv { namespace tstdepth {

bool isPrecisionSupported(int precision)
{
    switch (precision)
    {
    case PRECISION_FP32: return true;
    case PRECISION_BF16: return kernels::useBf16Kernels();
    default: return false;
    }
}

void checkPrecision(int precision, const char* what)
{
    if (precision != PRECISION_FP32 && precision != PRECISION_BF16)
        CV_Error(Error::StsOutOfRange, format("%s: unknown precision %d (use PRECISION_FP32 = 0 or "
                                              "PRECISION_BF16 = 1)",
                                              what, precision));
    if (!isPrecisionSupported(precision))
        CV_Error(Error::StsNotImplemented,
                 format("%s: PRECISION_BF16 needs a CPU with AVX512-BF16 "
                        "(and a build with the AVX-512 kernels, TSTDEPTH_DISABLE_AVX512 unset), which this "
                        "one lacks; check isPrecisionSupported() first, or use PRECISION_FP32",
                        what));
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
            s->setBf16(precision == PRECISION_BF16);
    }
}

}}  // namespace cv::tstdepth
