// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// DepthMetricsAccumulator: the dataset-level average of per-image metrics (doc/evaluation.md §3).
#include "../precomp.hpp"
#include "opencv2/tstdepth/evaluation.hpp"

namespace cv { namespace tstdepth {

DepthMetricsAccumulator::DepthMetricsAccumulator(EvalProtocol protocol, bool medianScaling)
    : protocol_(protocol), medianScaling_(medianScaling)
{}

DepthMetrics DepthMetricsAccumulator::evaluate(InputArray pred, InputArray gt, InputArray mask)
{
    const DepthMetrics m = evaluateDepth(pred, gt, protocol_, mask, medianScaling_);
    images_.push_back(m);
    return m;
}

void DepthMetricsAccumulator::add(const DepthMetrics& metrics)
{
    images_.push_back(metrics);
}

DepthMetrics DepthMetricsAccumulator::mean() const
{
    if (images_.empty())
        CV_Error(Error::StsError, "DepthMetricsAccumulator::mean(): no image was evaluated yet");
    DepthMetrics s;
    s.scale = 0;
    for (const DepthMetrics& m : images_)
    {
        s.delta1 += m.delta1;
        s.delta2 += m.delta2;
        s.delta3 += m.delta3;
        s.absRel += m.absRel;
        s.sqRel += m.sqRel;
        s.rmse += m.rmse;
        s.rmseLog += m.rmseLog;
        s.log10 += m.log10;
        s.silog += m.silog;
        s.scale += m.scale;
        s.validPixels += m.validPixels;
    }
    // The BTS / GLPDepth convention: the dataset's RMSE is the mean of per-image RMSEs, not the
    // RMSE of all pixels pooled.
    const double k = 1.0 / (double)images_.size();
    s.delta1 *= k;
    s.delta2 *= k;
    s.delta3 *= k;
    s.absRel *= k;
    s.sqRel *= k;
    s.rmse *= k;
    s.rmseLog *= k;
    s.log10 *= k;
    s.silog *= k;
    s.scale *= k;
    return s;
}

int DepthMetricsAccumulator::count() const
{
    return (int)images_.size();
}

std::vector<DepthMetrics> DepthMetricsAccumulator::perImage() const
{
    return images_;
}

void DepthMetricsAccumulator::reset()
{
    images_.clear();
}

}}  // namespace cv::tstdepth
