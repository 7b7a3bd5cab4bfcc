// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// evaluateDepth(): one image's metrics, computed as BTS's compute_errors() does (doc/evaluation.md
// §2), in double precision so that a 480x640 image's sums do not lose digits.
#include "../precomp.hpp"
#include "opencv2/tstdepth/evaluation.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace cv { namespace tstdepth {

namespace {

Mat toDouble(const Mat& m)
{
    Mat d;
    m.convertTo(d, CV_64F);
    return d;
}

// numpy.median: the mean of the two middle values for an even count.
double medianOf(std::vector<double> v)
{
    CV_Assert(!v.empty());
    const size_t n = v.size(), mid = n / 2;
    std::nth_element(v.begin(), v.begin() + mid, v.end());
    const double upper = v[mid];
    if (n % 2)
        return upper;
    const double lower = *std::max_element(v.begin(), v.begin() + mid);
    return 0.5 * (lower + upper);
}

}  // namespace

DepthMetrics evaluateDepth(InputArray _pred, InputArray _gt, EvalProtocol protocol, InputArray mask,
                           bool medianScaling)
{
    const Mat gtIn = _gt.getMat(), predIn = _pred.getMat();
    if (predIn.empty() || predIn.channels() != 1 || predIn.dims != 2 ||
        (predIn.depth() != CV_32F && predIn.depth() != CV_64F))
        CV_Error(Error::StsBadArg, "Predicted depth must be a non-empty 2-D CV_32FC1 or CV_64FC1 map "
                                   "in metres");
    Mat valid;
    getEvalMask(gtIn, protocol, valid, mask);  // also checks gt and mask
    const int n = countNonZero(valid);
    if (n == 0)
        CV_Error(
            Error::StsBadArg,
            format("No valid ground-truth pixel to evaluate (%dx%d HxW, protocol %d): the ground truth is "
                   "all zero / out of the protocol's range inside its crop, or the mask removes everything; "
                   "check the depth file's encoding (scale) and the --dataset choice",
                   gtIn.rows, gtIn.cols, (int)protocol));

    Mat pred = toDouble(predIn);
    if (pred.size() != gtIn.size())
    {
        // The paper evaluates at the ground truth's resolution (after GuidedDepth): upsample the
        // prediction rather than downsample the ground truth.
        Mat up;
        resize(pred, up, gtIn.size(), 0, 0, INTER_LINEAR);
        pred = up;
    }
    const Mat gt = toDouble(gtIn);

    std::vector<double> g, d;
    g.reserve(n);
    d.reserve(n);
    for (int y = 0; y < gt.rows; y++)
    {
        const uchar* v = valid.ptr<uchar>(y);
        const double* gp = gt.ptr<double>(y);
        const double* pp = pred.ptr<double>(y);
        for (int x = 0; x < gt.cols; x++)
            if (v[x])
            {
                g.push_back(gp[x]);
                d.push_back(pp[x]);
            }
    }

    double minDepth = 0, maxDepth = 0;
    getEvalDepthRange(protocol, minDepth, maxDepth);

    DepthMetrics m;
    m.validPixels = n;
    if (medianScaling)
    {
        // Monodepth2's order: scale the raw prediction, then clamp. Non-finite predictions would
        // make the median meaningless, so they are left out of it (they are clamped below).
        std::vector<double> finitePred;
        finitePred.reserve(d.size());
        for (double v : d)
            if (std::isfinite(v))
                finitePred.push_back(v);
        if (finitePred.empty())
            CV_Error(Error::StsBadArg, "Median scaling: the prediction has no finite value on the "
                                       "valid pixels");
        const double mp = medianOf(finitePred);
        if (!(mp > 0))
            CV_Error(Error::StsBadArg, format("Median scaling: the prediction's median over the valid "
                                              "pixels is %g; it must be positive",
                                              mp));
        m.scale = medianOf(g) / mp;
        for (double& v : d)
            v *= m.scale;
    }
    for (double& v : d)
    {
        // BTS: pred[pred < min] = min; pred[pred > max] = max; pred[isinf] = max; pred[isnan] = min.
        if (std::isnan(v))
            v = minDepth;
        v = std::min(std::max(v, minDepth), maxDepth);
        if (std::isinf(v))  // only +inf with EVAL_NONE, which has no cap: no finite metric exists
            CV_Error(Error::StsBadArg, "The prediction is +inf on a valid pixel and EVAL_NONE has no "
                                       "depth cap to clamp it to; fix the prediction or use a protocol");
    }

    const double t1 = 1.25, t2 = t1 * t1, t3 = t2 * t1;
    double c1 = 0, c2 = 0, c3 = 0, absRel = 0, sqRel = 0, se = 0, seLog = 0, l10 = 0, e1 = 0, e2 = 0;
    for (int i = 0; i < n; i++)
    {
        const double gi = g[i], di = d[i];
        const double ratio = std::max(gi / di, di / gi);
        c1 += ratio < t1;
        c2 += ratio < t2;
        c3 += ratio < t3;
        const double diff = di - gi;
        absRel += std::abs(diff) / gi;
        sqRel += diff * diff / gi;
        se += diff * diff;
        const double e = std::log(di) - std::log(gi);
        seLog += e * e;
        e1 += e;
        e2 += e * e;
        l10 += std::abs(std::log10(di) - std::log10(gi));
    }
    m.delta1 = c1 / n;
    m.delta2 = c2 / n;
    m.delta3 = c3 / n;
    m.absRel = absRel / n;
    m.sqRel = sqRel / n;
    m.rmse = std::sqrt(se / n);
    m.rmseLog = std::sqrt(seLog / n);
    m.log10 = l10 / n;
    const double meanE = e1 / n;
    // max(0, .) only guards against a rounding-level negative variance for a constant log error.
    m.silog = 100.0 * std::sqrt(std::max(0.0, e2 / n - meanE * meanE));
    return m;
}

}}  // namespace cv::tstdepth
