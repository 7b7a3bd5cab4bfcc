// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_PRECISION_SWITCH_HPP
#define OPENCV_TSTDEPTH_PRECISION_SWITCH_HPP

namespace cv { namespace tstdepth {

/** Implemented by the custom layers whose GEMMs have BF16 and int8 forms, so setPrecision
 *  (layers.hpp) can switch a loaded cv::dnn::Net without knowing each layer. Called only with a
 *  Precision this machine runs (isPrecisionSupported); never while a forward runs. */
class PrecisionSwitch
{
public:
    virtual ~PrecisionSwitch() {}
    virtual void setPrecision(int precision) = 0;
};

/** Throws a cv::Exception naming `what` (e.g. "tstdepth::setPrecision") unless `precision` is a
 *  Precision value (layers.hpp) this machine can run. */
void checkPrecision(int precision, const char* what);

}}  // namespace cv::tstdepth

#endif
